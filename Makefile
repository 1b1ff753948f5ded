# The two set-up commands of RASOR: `make run` and `make test`. Both install what is missing
# (Debian 12 packages), configure and build first.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
GENERATOR := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")
RASOR_DATA ?= $(abspath $(CURDIR)/../shared/data)
# Lets clones in other folders share the ccache (paths under the checkout become relative).
export CCACHE_BASEDIR := $(CURDIR)

.PHONY: all deps configure build run test bench screenshots model auto-chooser crossval package package-check clean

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

# Refreshes the committed README pictures (resources/screenshots) from the render test.
screenshots: build
	cd $(BUILD_DIR) && RASOR_DATA=$(RASOR_DATA) RASOR_UPDATE_SCREENSHOTS=1 ctest -L render --output-on-failure

bench: build
	$(BUILD_DIR)/app/rasor-cli bench --input $(RASOR_DATA)/mosd/learn --repeat 3

# auto's shipped chooser (resources/auto/chooser.json), fitted on all 45 mOSD learn scans; the
# same run prints the leave-one-category-out protocol of auto (a few minutes on 2 cores).
auto-chooser: build
	$(BUILD_DIR)/app/rasor-cli crossval --input $(RASOR_DATA)/mosd/learn --methods auto \
	  --candidates lccp,cbs,sci-generic-1 --write-chooser resources/auto/chooser.json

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

clean:
	rm -rf $(BUILD_DIR)
