#include "reldyn/plant/render.hpp"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <vector>

#include "headless_gl.hpp"
#include "plant_impl.hpp"
#include "reldyn/core/error.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types

namespace {

constexpr int kWidth = 640, kHeight = 400;

// Writes rgb (bottom row first, as OpenGL reads it) as a PNG; throws reldyn::Error on failure.
void write_png(const std::string& path, const std::vector<unsigned char>& rgb, int w, int h) {
  errno = 0;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error("cannot write '" + path + "': " + std::strerror(errno));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw Error("cannot write '" + path + "'");
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < h; ++y) png_write_row(png, const_cast<unsigned char*>(&rgb[3 * w * (h - 1 - y)]));  // flip
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw Error("cannot write '" + path + "': " + std::strerror(errno));
}

}  // namespace

struct Renderer::Impl {
  Impl(const Plant::Impl& p, std::string d, std::string n) : plant(p), dir(std::move(d)), name(std::move(n)) {}

  const Plant::Impl& plant;
  std::string dir, name;
  mjvScene scene{};
  mjvCamera camera{};
  mjvOption option{};
  mjrContext context{};
  std::vector<unsigned char> rgb = std::vector<unsigned char>(3 * kWidth * kHeight);
  std::vector<std::vector<unsigned char>> snapshots;
  FILE* video = nullptr;

  void draw() {
    mjv_updateScene(plant.model, plant.data, &option, nullptr, &camera, mjCAT_ALL, &scene);
    mjr_setBuffer(mjFB_OFFSCREEN, &context);  // an RGB-D camera may have bound its own buffer
    const mjrRect viewport{0, 0, kWidth, kHeight};
    mjr_render(viewport, &scene, &context);
    char label[64];
    std::snprintf(label, sizeof(label), "t = %.1f s", plant.data->time);
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, label, name.c_str(), &context);
    mjr_readPixels(rgb.data(), nullptr, viewport, &context);
  }
};

Renderer::Renderer(const Plant& plant, std::string dir, std::string name, double video_fps) {
  if (!headless_gl_error().empty()) {
    std::cerr << "reldyn: warning: " << headless_gl_error() << ", renders skipped\n";
    return;
  }
  impl_.reset(new Impl(PlantAccess::of(plant), std::move(dir), std::move(name)));
  Impl& r = *impl_;
  mjv_defaultScene(&r.scene);
  mjv_defaultCamera(&r.camera);
  mjv_defaultOption(&r.option);
  mjr_defaultContext(&r.context);
  r.option.geomgroup[2] = 0;  // hide the chain's collision box
  mjv_makeScene(r.plant.model, &r.scene, 2000);
  mjr_makeContext(r.plant.model, &r.context, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &r.context);
  r.camera.type = mjCAMERA_FIXED;
  const int cabinet = mj_name2id(r.plant.model, mjOBJ_CAMERA, "cabinet");
  r.camera.fixedcamid = cabinet >= 0 ? cabinet : mj_name2id(r.plant.model, mjOBJ_CAMERA, "front");
  if (video_fps > 0) {
    const std::string cmd = "ffmpeg -loglevel error -y -f rawvideo -pixel_format rgb24 -video_size " +
                            std::to_string(kWidth) + "x" + std::to_string(kHeight) + " -framerate " +
                            std::to_string(video_fps) + " -i - -vf vflip -pix_fmt yuv420p '" + r.dir + "/" + r.name + ".mp4'";
    r.video = popen(cmd.c_str(), "w");
    if (!r.video) std::cerr << "reldyn: warning: cannot start ffmpeg, no video\n";
  }
}

Renderer::~Renderer() {
  if (!impl_) return;
  if (impl_->video) pclose(impl_->video);
  mjr_freeContext(&impl_->context);
  mjv_freeScene(&impl_->scene);
}

bool Renderer::ok() const { return impl_ != nullptr; }

void Renderer::snapshot() {
  if (!impl_) return;
  impl_->draw();
  write_png(impl_->dir + "/" + impl_->name + "_" + std::to_string(impl_->snapshots.size()) + ".png", impl_->rgb, kWidth,
            kHeight);
  impl_->snapshots.push_back(impl_->rgb);
}

void Renderer::video_frame() {
  if (!impl_ || !impl_->video) return;
  impl_->draw();
  if (std::fwrite(impl_->rgb.data(), 1, impl_->rgb.size(), impl_->video) != impl_->rgb.size()) {
    throw Error("cannot write the video '" + impl_->dir + "/" + impl_->name + ".mp4'");
  }
}

void Renderer::finish() {
  if (!impl_) return;
  Impl& r = *impl_;
  const std::size_t n = r.snapshots.size();
  if (n > 0) {
    std::vector<unsigned char> strip(3 * kWidth * n * kHeight);
    for (std::size_t k = 0; k < n; ++k) {
      for (int y = 0; y < kHeight; ++y) {
        std::copy(&r.snapshots[k][3 * kWidth * y], &r.snapshots[k][3 * kWidth * (y + 1)],
                  &strip[3 * (static_cast<std::size_t>(y) * kWidth * n + k * kWidth)]);
      }
    }
    write_png(r.dir + "/" + r.name + "_strip.png", strip, static_cast<int>(kWidth * n), kHeight);
  }
  if (r.video && pclose(r.video) != 0) {
    r.video = nullptr;
    throw Error("cannot write the video '" + r.dir + "/" + r.name + ".mp4' (ffmpeg failed)");
  }
  r.video = nullptr;
}

}  // namespace reldyn::sim
