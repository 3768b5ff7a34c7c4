# eq-tools: a thin front for CMake.
#   make            build (build/)
#   make check      set up test dependencies, build, run every test (unit, CLI, man pages, examples)
#   make demo       set up, build the tools and plug-ins only (no tests), run the main example:
#                   a policy wrapped by eq-tools, the benchmark at its small size (minutes)
#   make demo-full  the same with the benchmark at full size (1, 10, 100 demonstrations)
#   make demo-sim   a learned policy in a MuJoCo tabletop, closed loop, raw against wrapped
#                   (examples/sim; small: minutes); demo-sim-full the whole table
#   make install    install the tools, plug-ins and man pages (PREFIX=/usr/local)
#   make bench      run the benchmarks under bench/
#   make format     clang-format every C++ file
#   make sanitize   build and test with AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)
#   make fuzz       build the libFuzzer targets (clang; build-fuzz/) and run each FUZZ_SECONDS
#                   (default 30; tests/fuzz/README.md)
BUILD ?= build
PREFIX ?= /usr/local
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=
FUZZ_SECONDS ?= 30
# Sanitizer reports go to files under build-asan/sanitizer/ (and make a tool exit 86 or 87, which
# fails its test); `make sanitize` fails when any report was written, even by a test that
# tolerated the status.
SANITIZER_LOGS = $(CURDIR)/build-asan/sanitizer
# The sanitizer build has no TorchScript plug-in (libtorch is not instrumented; CMakeLists.txt), so
# the tests that need it are not run there, rather than counted as skipped: every such test has
# "Torch" or "torch" in its CTest name (TorchScriptScorerTest.*, cli.eq-score_torchscript, ...).
SANITIZE_EXCLUDE = [Tt]orch

.PHONY: all setup setup-test setup-sim configure tools check demo demo-full demo-sim demo-sim-full install bench format sanitize fuzz clean

all: configure
	cmake --build $(BUILD) -j $(JOBS)

setup:
	scripts/setup-deps

setup-test:
	scripts/setup-deps --test

# Configured on every make, not only when there is no cache: a library installed after the
# first configure (make demo, then make check, which installs the test packages) is found then,
# because CMake searches again for every result its cache holds as NOTFOUND. When nothing
# changed this costs a fraction of a second, and only its errors are shown.
configure:
	@if [ -f $(BUILD)/CMakeCache.txt ]; then \
	  cmake -S . -B $(BUILD) -DCMAKE_INSTALL_PREFIX=$(PREFIX) $(CMAKE_FLAGS) >/dev/null; \
	else cmake -S . -B $(BUILD) -DCMAKE_INSTALL_PREFIX=$(PREFIX) $(CMAKE_FLAGS); fi

# scripts/run-tests runs CTest and ends with "tests: N run, P passed, F failed, S skipped"; with
# CI=true a skipped test fails it unless tests/allowed-skips.txt lists it with its reason.
check: setup-test
	$(MAKE) all
	scripts/run-tests $(BUILD) -j $(JOBS)

tools: configure
	cmake --build $(BUILD) --target tools -j $(JOBS)

demo: setup
	$(MAKE) tools
	PATH="$(CURDIR)/$(BUILD):$$PATH" bash examples/demo.sh
	EQ_BIN="$(CURDIR)/$(BUILD)" /usr/bin/python3 examples/pickplace/benchmark.py --small

demo-full: setup
	$(MAKE) tools
	EQ_BIN="$(CURDIR)/$(BUILD)" /usr/bin/python3 examples/pickplace/benchmark.py

# The tabletop is built only when MuJoCo and EGL are found: setup-deps --sim installs them, with
# torch, websockets and msgpack for its policy and the eq-serve row (make demo does not need them).
setup-sim:
	scripts/setup-deps --sim

demo-sim: setup-sim
	$(MAKE) tools
	@test -x $(BUILD)/tabletop || { echo "make demo-sim: the tabletop was not built (see cmake's examples/sim line)" >&2; exit 2; }
	EQ_BIN="$(CURDIR)/$(BUILD)" /usr/bin/python3 examples/sim/benchmark.py --small

demo-sim-full: setup-sim
	$(MAKE) tools
	@test -x $(BUILD)/tabletop || { echo "make demo-sim-full: the tabletop was not built (see cmake's examples/sim line)" >&2; exit 2; }
	EQ_BIN="$(CURDIR)/$(BUILD)" /usr/bin/python3 examples/sim/benchmark.py

install: all
	cmake --install $(BUILD)

bench: all
	scripts/setup-deps --bench
	bash bench/run.sh $(BUILD)

format:
	find lib tools tests bench examples/sim -name '*.cpp' -o -name '*.hpp' | xargs clang-format -i

sanitize: setup-test
	$(MAKE) all BUILD=build-asan CMAKE_FLAGS="-DEQ_SANITIZE=ON -DEQ_WERROR=ON -DEQ_BUILD_BENCH=OFF \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO='-O2 -g1 -DNDEBUG'"
	rm -rf $(SANITIZER_LOGS) && mkdir -p $(SANITIZER_LOGS)
	ASAN_OPTIONS=detect_leaks=1:exitcode=86:log_path=$(SANITIZER_LOGS)/asan \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:exitcode=87:log_path=$(SANITIZER_LOGS)/ubsan \
	  scripts/run-tests build-asan -j $(JOBS) -L 'unit|cli' -E '$(SANITIZE_EXCLUDE)'
	@if [ -n "$$(ls -A $(SANITIZER_LOGS))" ]; then \
	  echo "sanitize: sanitizer reports in $(SANITIZER_LOGS):" >&2; \
	  head -n 30 $(SANITIZER_LOGS)/* >&2; exit 1; fi
	@echo "sanitize: no sanitizer reports"

fuzz: setup-test
	bash tests/fuzz/run.sh -j $(JOBS) all $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD) build-asan build-fuzz
