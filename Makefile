# The README's two commands: `make run` and `make test`. Both install what is missing first.
BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=

.PHONY: setup configure build run test asan bench fuzz image clean

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

configure: setup $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The mission server on the embedded database, with a demo mission (Base Config, simulated)
# running; it prints the URL. PORT=8081 make run for another port. Ctrl-C stops it cleanly.
PORT ?= 8080
run: build
	$(BUILD)/unisat serve --port $(PORT) --db $(BUILD)/unisat.db --demo

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	$(MAKE) --no-print-directory asan

# AddressSanitizer + UndefinedBehaviorSanitizer build of everything, running every C++ test
# (the browser tests run in the Release tree only). -g1: line tables for the sanitizers'
# stack traces, without the full debug info that doubles compile time. -O1 (AddressSanitizer's
# recommended level): the Beast files compile in half the time they take at -O2 under the
# sanitizers (server/http/http_session.cpp: 145 s at -O2, 70 s at -O1).
asan: setup
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
	  -DUNISAT_SANITIZE=ON -DUNISAT_WEB=OFF $(CMAKE_ARGS)
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS)

bench: build
	@mkdir -p $(BUILD)/bench
	$(BUILD)/bench_filter data/missions/base.json $(BUILD)/bench/filter.json
	$(BUILD)/bench_demo_scene $(BUILD)/bench/demo-scene.json
	$(BUILD)/bench_planner data/missions/base.json $(BUILD)/bench/planner.json
	$(BUILD)/bench_stream 50 30 $(BUILD)/bench/stream.json
	$(BUILD)/bench_history $(BUILD)/bench/history.json
	$(BUILD)/bench_tick_size $(BUILD)/bench/tick_size.json
	$(BUILD)/bench_startup 10 $(BUILD)/bench/startup.json
	bash scripts/bench_rest.sh $(BUILD) $(BUILD)/bench/rest.json 20 64
	$(BUILD)/bench_soak 20 100 600 $(BUILD)/bench/soak.json
	$(BUILD)/unisat bench --scenario base --planners unisat,multiobjective --runs 100 --seed 1 \
	  --out $(BUILD)/bench/study-base.json --svg $(BUILD)/bench/study-base.svg

# libFuzzer targets (tests/fuzz) built with clang in $(FUZZ_BUILD)/, each run for FUZZ_SECONDS
# (default 600) on the committed corpus; fails on a crash, a hang (10 s) or a sanitizer report
# (scripts/fuzz.sh: FUZZ_TARGETS, FUZZ_MERGE). `make test` replays the corpus without libFuzzer.
FUZZ_BUILD   ?= build-fuzz
FUZZ_SECONDS ?= 600
fuzz: setup
	FUZZ_BUILD=$(FUZZ_BUILD) FUZZ_SECONDS=$(FUZZ_SECONDS) JOBS=$(JOBS) bash scripts/fuzz.sh

# The container image of docker/Dockerfile, built without a Docker daemon (Debian's buildah,
# base images from debootstrap when absent) and smoke-tested (scripts/image.sh; needs root).
image:
	bash scripts/image.sh

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD)
