# Thin wrapper over CMake (as in Neovim). Every goal runs scripts/setup first.
# Keep the nested makes that cmake --build runs from printing every folder they enter.
MAKEFLAGS += --no-print-directory
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
# make test-sanitize: the whole suite under AddressSanitizer + UndefinedBehaviorSanitizer, in its
# own build folder. Any UB report fails the test (no recovery); LeakSanitizer runs at every exit,
# with only the third-party leaks of tests/sanitize/lsan.supp suppressed.
SANITIZE_DIR ?= build-sanitize
SANITIZE_FLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
SANITIZE_ENV := ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:check_initialization_order=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# make fuzz: libFuzzer targets (tests/fuzz, clang, -fsanitize=fuzzer,address,undefined), each run
# for FUZZ_SECONDS on its seed corpus in $(FUZZ_DIR)/corpus.
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60

.PHONY: all setup configure build test test-sanitize fuzz demo bench golden format clean

all: build

setup:
	@scripts/setup

configure: setup
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

test-sanitize: setup
	@cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g" \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE_FLAGS)" \
	  $(CMAKE_FLAGS) >/dev/null
	@$(SANITIZE_ENV) cmake --build $(SANITIZE_DIR) -j $(JOBS)
	@cd $(SANITIZE_DIR) && $(SANITIZE_ENV) ctest --output-on-failure -j $(JOBS)

fuzz: setup
	@scripts/setup fuzz
	@cmake -S . -B $(FUZZ_DIR) -DCODEDVO_FUZZ=ON -DCMAKE_BUILD_TYPE=Sanitize \
	  -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g" -DCMAKE_CXX_COMPILER=clang++ $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzz_all
	@$(SANITIZE_ENV) tests/fuzz/run $(FUZZ_DIR) $(FUZZ_SECONDS)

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
	@rm -rf $(BUILD_DIR) $(SANITIZE_DIR) $(FUZZ_DIR)
