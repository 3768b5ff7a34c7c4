# eq-tools: a thin front for CMake.
#   make            build (build/)
#   make check      set up test dependencies, build, run every test (unit, CLI, man pages, examples)
#   make demo       set up, build, run the main example: a policy wrapped by eq-tools
#   make install    install the tools, plug-ins and man pages (PREFIX=/usr/local)
#   make bench      run the benchmarks under bench/
#   make format     clang-format every C++ file
#   make sanitize   build and test with AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)
BUILD ?= build
PREFIX ?= /usr/local
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all setup setup-test configure check demo install bench format sanitize clean

all: configure
	cmake --build $(BUILD) -j $(JOBS)

setup:
	scripts/setup-deps

setup-test:
	scripts/setup-deps --test

configure:
	@test -f $(BUILD)/CMakeCache.txt || cmake -S . -B $(BUILD) -DCMAKE_INSTALL_PREFIX=$(PREFIX) $(CMAKE_FLAGS)

check: setup-test
	$(MAKE) all
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

demo: setup
	$(MAKE) all
	PATH="$(CURDIR)/$(BUILD):$$PATH" bash examples/demo.sh

install: all
	cmake --install $(BUILD)

bench: all
	bash bench/run.sh $(BUILD)

format:
	find lib tools tests bench -name '*.cpp' -o -name '*.hpp' | xargs clang-format -i

sanitize: setup-test
	$(MAKE) all BUILD=build-asan CMAKE_FLAGS="-DEQ_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug"
	cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) build-asan
