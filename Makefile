# Thin wrapper over CMake (as in Neovim). Every goal runs scripts/setup first.
# Keep the nested makes that cmake --build runs from printing every folder they enter.
MAKEFLAGS += --no-print-directory
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
# make test-sanitize: the whole suite under AddressSanitizer + UndefinedBehaviorSanitizer, built
# by clang with line tables only (the reports' stacks need files and lines, not variables; it
# compiles and links faster than -g) in its own folder with -DCODEDVO_FUZZ=ON
# (cmake/CodedvoFuzz.cmake), so that make fuzz links its libFuzzer targets against the same
# instrumented libraries. Any UB report fails the test (no recovery); LeakSanitizer runs at
# every exit, with only the third-party leaks of tests/sanitize/lsan.supp suppressed.
# The Slurm test (label cluster) runs in make test only.
SANITIZE_DIR ?= build-sanitize
# The sanitizer build is also the build without libtorch (-DCODEDVO_WITH_TORCH=OFF) that CI must
# configure and build (issue 12): its suite then checks train / predict's message for that case.
# libtorch itself is not instrumented, and the depth net's own code (the loop, the run files,
# prediction) is in the libtorch-free target that this build tests under the sanitizers.
SANITIZE_TORCH ?= OFF
# The suite takes full malloc stacks (fast_unwind_on_malloc=0, about 10 % slower): the fast
# unwinder stops in uninstrumented libstdc++, before the OpenImageIO frame the suppression names.
# The fuzz targets keep fast stacks (5x more executions): none of them reaches that leak, since
# PNGs (glTF textures too) are decoded by libpng directly (core/png_codec.h).
SANITIZE_ASAN := detect_leaks=1:strict_string_checks=1:check_initialization_order=1
SANITIZE_ENV = ASAN_OPTIONS=$(SANITIZE_ASAN)$(1) \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# make fuzz: every libFuzzer target (tests/fuzz) for FUZZ_SECONDS on its seed corpus.
FUZZ_SECONDS ?= 60

.PHONY: all setup configure build test sanitize-configure test-sanitize fuzz demo bench golden format clean

all: build

setup:
	@scripts/setup

configure: setup
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

sanitize-configure: setup
	@scripts/setup fuzz
	@cmake -S . -B $(SANITIZE_DIR) -DCODEDVO_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ \
	  -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -gline-tables-only" \
	  -DCODEDVO_WITH_TORCH=$(SANITIZE_TORCH) $(CMAKE_FLAGS) >/dev/null

test-sanitize: sanitize-configure
	@$(call SANITIZE_ENV,:fast_unwind_on_malloc=0) cmake --build $(SANITIZE_DIR) -j $(JOBS)
	@cd $(SANITIZE_DIR) && $(call SANITIZE_ENV,:fast_unwind_on_malloc=0) ctest --output-on-failure -j $(JOBS) -LE cluster

fuzz: sanitize-configure
	@cmake --build $(SANITIZE_DIR) -j $(JOBS) --target fuzz_all
	@$(call SANITIZE_ENV,) tests/fuzz/run $(SANITIZE_DIR) $(FUZZ_SECONDS)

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
	@rm -rf $(BUILD_DIR) $(SANITIZE_DIR)
