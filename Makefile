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

# Both experiments of the paper in the MuJoCo plant (docs/control.md): metrics, logs, plots, renders.
run: build
	$(BUILD)/bin/reldyn sim scenarios/chain_cleaning.yaml --out results/chain_cleaning
	$(BUILD)/bin/reldyn sim scenarios/cabinet_doors.yaml --out results/cabinet_doors
	@echo "plots:   results/chain_cleaning/plots/ results/cabinet_doors/plots/"
	@echo "renders: results/chain_cleaning/render/ results/cabinet_doors/render/"

clean:
	rm -rf $(BUILD)
