# Perception: foam-marker spots from RGB-D frames. Core + OpenCV (private: the API has plain
# images), no simulator, so the same library runs on the real sensor's frames. Its settings and
# their check are a library of their own without OpenCV, for the scenario loader (the robot side
# reads scenario files and links no OpenCV).
add_library(reldyn_vision_config foam_spot_config.cpp)
target_link_libraries(reldyn_vision_config PUBLIC reldyn_core PRIVATE reldyn_warnings)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(reldyn_vision rgbd_frame.cpp foam_spots.cpp figures.cpp)
target_link_libraries(reldyn_vision PUBLIC reldyn_vision_config PRIVATE ${OpenCV_LIBS} reldyn_warnings)
target_include_directories(reldyn_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
