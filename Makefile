# reldyn: `make` installs missing Debian packages and builds; `make test` runs every test;
# `make run` runs the project's main job.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: all deps configure build test run clean

all: build

deps:
	scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

run: build
	$(BUILD)/bin/reldyn terms models/dual_lwr4.yaml --q 0.3,0.5,-0.2,-1.2,0.4,0.8,0.1,-0.3,0.6,0.2,-1.1,-0.4,0.7,0.2

clean:
	rm -rf $(BUILD)
