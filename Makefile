# Thin wrapper over CMake (as in Neovim). Every goal runs scripts/setup first.
# Keep the nested makes that cmake --build runs from printing every folder they enter.
MAKEFLAGS += --no-print-directory
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all setup configure build test demo bench golden format clean

all: build

setup:
	@scripts/setup

configure: setup
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

demo: build
	@scripts/demo $(BUILD_DIR)/bin/codedvo out/demo

bench: build
	@scripts/setup bench
	@scripts/bench $(BUILD_DIR)

golden: build
	@$(BUILD_DIR)/bin/codedvo_golden tests/golden

format: setup
	@git ls-files '*.h' '*.cc' | xargs clang-format -i

clean:
	@rm -rf $(BUILD_DIR)
