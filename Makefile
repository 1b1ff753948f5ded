# The two set-up commands of RASOR: `make run` and `make test`. Both install what is missing
# (Debian 12 packages), configure and build first.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
GENERATOR := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")
RASOR_DATA ?= $(abspath $(CURDIR)/../shared/data)
# Lets clones in other folders share the ccache (paths under the checkout become relative).
export CCACHE_BASEDIR := $(CURDIR)

.PHONY: all deps configure build run test bench bench-live bench-scaling screenshots model grouping-model auto-chooser crossval clutter-eval package package-check clean fuzz sanitize robustness

# The default recognition model ships in resources/models (generated, committed): `make run`
# opens the window without training. `make model` retrains it from its recipe
# (core/recognition/default_model.h: the five known objects on the virtual turntable, 12 deg
# steps at 10-50 deg elevation, 750 views, a few minutes) and writes identical bytes from the same
# sources; tst_default_model tells when the object files, options or format changed since.
MODEL := resources/models/default.vfh

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD_DIR)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD_DIR) $(GENERATOR) $(CMAKE_FLAGS)

configure: deps $(BUILD_DIR)/CMakeCache.txt

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

model: build
	$(BUILD_DIR)/app/rasor-cli train --default --out $(MODEL)

run: build
	$(BUILD_DIR)/app/rasor --model $(MODEL) $(ARGS)

test: build
	cd $(BUILD_DIR) && RASOR_DATA=$(RASOR_DATA) ctest --output-on-failure -j $(JOBS) --no-tests=error

# Refreshes the committed README pictures (resources/screenshots) and the render baselines
# (tests/render/baselines) from the render test; the suite itself only compares against them.
screenshots: build
	cd $(BUILD_DIR) && RASOR_DATA=$(RASOR_DATA) RASOR_UPDATE_SCREENSHOTS=1 ctest -L render --output-on-failure

# The shipped default model of the `grouping` algorithm: trained on all 45 mOSD learn scans with a
# fixed backend and seed, so a rebuild writes the same bytes (committed in resources/models/).
GROUPING_BACKEND ?= xgboost
grouping-model: build
	$(BUILD_DIR)/app/rasor-cli train-grouping --scans $(RASOR_DATA)/mosd/learn --backend $(GROUPING_BACKEND) --seed 1 \
	  --out resources/models/grouping-default.rgm

bench: build
	$(BUILD_DIR)/app/rasor-cli bench --input $(RASOR_DATA)/mosd/learn --repeat 3 --model $(MODEL)

# How each algorithm's time grows with the input (README "Costs that scale"): the default tabletop
# scene from the virtual Kinect at 160x120 .. 1280x960 and, at 640x480, voxel sizes 2 cm .. 5 mm.
bench-scaling: build
	$(BUILD_DIR)/app/rasor-cli bench --scaling scenes/tabletop/default.json --repeat 3

# The live-view benchmark of the README (GUI section): the recorded stream and a 30-frame
# virtual-Kinect scene (rendered here into the build folder, never committed), each with cbs and
# display only, 10 s at 30 Hz in the real window under Xvfb (llvmpipe), 1280x720.
LIVE_SCENE := $(BUILD_DIR)/bench-live/tabletop-30
bench-live: build
	rm -rf $(LIVE_SCENE) && $(BUILD_DIR)/app/rasor-cli synth scenes/tabletop/default.json -n 30 -o $(LIVE_SCENE)
	uptime
	for src in $(RASOR_DATA)/pcl/stream $(LIVE_SCENE); do for mode in "" --display-only; do \
	  xvfb-run -a -s "-screen 0 1280x800x24" $(BUILD_DIR)/app/rasor --algorithm cbs --size 1280x720 \
	    --bench-replay $$src --seconds 10 $$mode || exit 1; done; done
	uptime

# auto's shipped chooser (resources/auto/chooser.json), fitted on all 45 mOSD learn scans; the
# same run prints the leave-one-category-out protocol of auto (a few minutes on 2 cores).
auto-chooser: build
	$(BUILD_DIR)/app/rasor-cli crossval --input $(RASOR_DATA)/mosd/learn --methods auto \
	  --write-chooser resources/auto/chooser.json

# A third domain: 60 random virtual-Kinect clutter scenes (scenes/make_clutter.py), every
# algorithm's defaults, overlap F per algorithm (a few minutes; not part of `make test`).
clutter-eval: build
	bash scripts/clutter-eval.sh $(BUILD_DIR)/app/rasor-cli $(BUILD_DIR)/clutter

# The protocol table of the README: every method, per fold, plus the generated scenes.
crossval: build
	$(BUILD_DIR)/app/rasor-cli crossval --input $(RASOR_DATA)/mosd/learn --scenes --out $(BUILD_DIR)/crossval.json

# The Debian package (CPack; dependencies from dpkg-shlibdeps): $(BUILD_DIR)/rasor_VERSION_ARCH.deb.
package: build
	cd $(BUILD_DIR) && cpack -G DEB

# Slow checks of the package, not part of `make test`: lintian, and an install into a fresh
# Debian 12 chroot made with debootstrap (scripts/package-check.sh).
package-check: package
	bash scripts/package-check.sh $(BUILD_DIR)

# --- Hardening (not part of `make test`: minutes, not seconds) ------------------------------
# libFuzzer harnesses (tests/fuzz/) in their own clang build with ASan + UBSan, each run for
# FUZZ_SECONDS; crash inputs go to build-fuzz/fuzz/<name>/artifacts.
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZERS ?= pcd ply params sweep scene_description annotation model selector
# Eigen stops trusting malloc's 16-byte alignment under ASan (__SANITIZE_ADDRESS__) and offsets
# its aligned blocks by hand, while Debian's PCL (no ASan) frees them with plain free(): a block a
# RASOR unit grows inside PCL's octree is freed by PCL's supervoxels 16 bytes off ("attempting
# free on address which was not malloc()-ed", tst_lccp and tst_algorithms). glibc's and ASan's
# malloc are 16-byte aligned on x86-64, so both sides are told the same, as in a normal build.
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer \
  -DEIGEN_MALLOC_ALREADY_ALIGNED=1
fuzz: build
	@bash scripts/install-deps.sh fuzz
	cmake -S . -B $(FUZZ_DIR) $(GENERATOR) -DRASOR_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
	  -DCMAKE_CXX_FLAGS="$(SAN_FLAGS) -fsanitize=fuzzer-no-link" \
	  -DCMAKE_EXE_LINKER_FLAGS="$(SAN_FLAGS)"
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZERS))
	RASOR_DATA=$(RASOR_DATA) bash tests/fuzz/run.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(FUZZERS)

# ASan + UBSan build of core, CLI, GUI and tests in its own folder, then the whole suite. The
# instrumented code runs 5-20x slower: the tests' timed bounds scale (RASOR_TEST_TIME_SCALE), and
# Qt Test's 300 s watchdog per test function (it aborted tst_scene_library) and ctest's limit
# are raised.
SAN_DIR ?= build-sanitize
sanitize: deps
	cmake -S . -B $(SAN_DIR) $(GENERATOR) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
	  -DCMAKE_CXX_FLAGS="$(SAN_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(SAN_FLAGS)"
	cmake --build $(SAN_DIR) -j $(JOBS)
	cd $(SAN_DIR) && RASOR_DATA=$(RASOR_DATA) RASOR_TEST_TIME_SCALE=4 QTEST_FUNCTION_TIMEOUT=3600000 \
	  ASAN_OPTIONS=detect_leaks=0:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) --timeout 7200 --no-tests=error $(CTEST_ARGS)

# The malformed-file corpus (tests/robustness) through every CLI loader: counts crashes, hangs,
# memory, internal errors, unnamed or multi-line messages and leftovers.
robustness: build
	python3 tests/robustness/make_corpus.py $(BUILD_DIR)/robustness --cli $(BUILD_DIR)/app/rasor-cli
	python3 tests/robustness/run_corpus.py $(BUILD_DIR)/robustness --cli $(BUILD_DIR)/app/rasor-cli \
	  --report $(BUILD_DIR)/robustness/report.json

clean:
	rm -rf $(BUILD_DIR)
