# The two set-up commands of RASOR: `make run` and `make test`. Both install what is missing
# (Debian 12 packages), configure and build first.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
GENERATOR := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")
RASOR_DATA ?= $(abspath $(CURDIR)/../shared/data)
# Lets clones in other folders share the ccache (paths under the checkout become relative).
export CCACHE_BASEDIR := $(CURDIR)

.PHONY: all deps configure build run test bench screenshots model package package-check clean

# Recognition model of the five known objects for `make run`, trained once from the virtual
# turntable: 12 deg steps at the sensor elevations 10-50 deg that the scene library's cameras
# and objects span (750 views, two to three minutes; the full 3 deg x 6 elevations turntable of
# `rasor-cli synth-turntable` takes several minutes more).
MODEL := $(BUILD_DIR)/models/default.vfh
MODEL_OBJECTS := KAFFEEMASCHINE KAFFEEKANNE PRINGLES PFANNER CHOCLAIT-CHIPS

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD_DIR)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD_DIR) $(GENERATOR) $(CMAKE_FLAGS)

configure: deps $(BUILD_DIR)/CMakeCache.txt

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# Retrained when the model format or the descriptor changes.
$(MODEL): core/recognition/model.h core/recognition/vfh.h | build
	@echo "Training the recognition model $(MODEL) (once)"
	@for o in $(MODEL_OBJECTS); do \
	  $(BUILD_DIR)/app/rasor-cli synth-turntable $$o --out $(BUILD_DIR)/models/views/$$o --step-deg 12 --elevations 10,20,30,40,50 >/dev/null || exit 1; \
	done
	$(BUILD_DIR)/app/rasor-cli train --views $(addprefix $(BUILD_DIR)/models/views/,$(MODEL_OBJECTS)) --out $@.tmp && mv $@.tmp $@

model: $(MODEL)

run: build $(MODEL)
	$(BUILD_DIR)/app/rasor --model $(MODEL) $(ARGS)

test: build
	cd $(BUILD_DIR) && RASOR_DATA=$(RASOR_DATA) ctest --output-on-failure -j $(JOBS) --no-tests=error

# Refreshes the committed README pictures (resources/screenshots) from the render test.
screenshots: build
	cd $(BUILD_DIR) && RASOR_DATA=$(RASOR_DATA) RASOR_UPDATE_SCREENSHOTS=1 ctest -L render --output-on-failure

bench: build
	$(BUILD_DIR)/app/rasor-cli bench --input $(RASOR_DATA)/mosd/learn --repeat 3

# The Debian package (CPack; dependencies from dpkg-shlibdeps): $(BUILD_DIR)/rasor_VERSION_ARCH.deb.
package: build
	cd $(BUILD_DIR) && cpack -G DEB

# Slow checks of the package, not part of `make test`: lintian, and an install into a fresh
# Debian 12 chroot made with debootstrap (scripts/package-check.sh).
package-check: package
	bash scripts/package-check.sh $(BUILD_DIR)

clean:
	rm -rf $(BUILD_DIR)
