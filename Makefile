# Vicinity: the two commands are `make run` and `make test` (see README.md).
# Every target installs missing Debian packages first (deps/apt-packages.txt, via deps/install.sh).
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := build

BUILD    ?= build
JOBS     ?= $(shell nproc)
RELEASE  := $(BUILD)/release
ASAN     := $(BUILD)/asan
TSAN     := $(BUILD)/tsan
TSAN_TBB := $(BUILD)/tsan-tbb
VICINITY := $(RELEASE)/bin/vicinity
DEMO     := $(BUILD)/demo/fireball.ply
# Debian's interpreter, which has the python3-* packages of deps/ (not whatever python3 is first on PATH).
PYTHON   := /usr/bin/python3
# Built with AddressSanitizer + UBSan: the suites that parse untrusted input (loaders, image,
# texture and frame readers, client messages, REST bodies and paths, the job queue's SQLite and threads), the
# hand-vectorised edge and codec loops, and the live bakes (threads, spill files, lock-free textures).
ASAN_TESTS := src/scene/scene_tests src/base/base_tests src/imageio/imageio_tests src/edges/edges_tests src/codec/codec_tests \
              src/textures/textures_tests src/net/net_tests src/session/session_tests src/jobs/jobs_tests src/catalog/catalog_tests src/api/api_tests \
              src/live/live_tests
# Built with ThreadSanitizer: the transport (net) and the suites whose code runs on several threads
# (the sessions and their render workers, the job queue, the catalog, the bake's tasks), run
# against a TSan build of oneTBB (deps/tsan-tbb.sh, cached in $(TSAN_TBB)) so that TBB's
# happens-before is visible; what is suppressed and why: server/tsan.supp.
TSAN_TESTS := src/net/net_tests src/session/session_tests src/jobs/jobs_tests src/catalog/catalog_tests src/bake/bake_tests

# `make test` prints one line per phase, "time: NAME W s wall, U+S s CPU (user+sys)" (bash's
# `time`: the wall clock, and the user and system seconds of everything the phase ran), so a CI
# log shows where the minutes went; the CPU seconds stay comparable on a machine shared with
# other builds. Use: @$(call timed,NAME) COMMAND (the recipe still fails when COMMAND does).
MAKE_START := $(shell date +%s)
timed = TIMEFORMAT="time: $(1) %0R s wall, %0U+%0S s CPU (user+sys)"; time

# The sanitizer build's optimisation: -O1 (the level AddressSanitizer's documentation suggests:
# the same checks, less code inlined away) and -g1 (line tables only: reports keep file:line);
# it compiles in far less time than RelWithDebInfo's -O2 -g (docs/BENCHMARKS.md, "make test time").
# The ThreadSanitizer build uses the same.
ASAN_FLAGS := -O1 -g1 -DNDEBUG
# The sanitizer builds' configuration: $(call configure_sanitized,DIR,SANITIZERS[,MORE CMAKE ARGS]).
comma := ,
configure_sanitized = cmake -S server -B $(1) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$(ASAN_FLAGS)" \
  -DVICINITY_SANITIZE=$(2) -DVICINITY_BENCH=OFF $(3) >/dev/null

.PHONY: deps build build-server web venv run test test-unit test-asan test-tsan test-integration test-web test-e2e test-load loadtest bench image test-image image-clean clean

deps:
	@deps/install.sh

CONFIGURE_RELEASE := cmake -S server -B $(RELEASE) -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
build: deps web
	@$(CONFIGURE_RELEASE)
	@$(call timed,release build) cmake --build $(RELEASE) -j $(JOBS)

# The server and the client only (the image's build stage, docker/Dockerfile): the same release
# binary as `make build` and web/dist, without compiling the unit tests and benchmarks.
build-server: deps web
	@$(CONFIGURE_RELEASE)
	@$(call timed,server build) cmake --build $(RELEASE) -j $(JOBS) --target vicinity

# The browser client (web/, docs/WEB.md): `npm ci` whenever package-lock.json is newer than the
# installed tree, then the Vite build into web/dist (what `vicinity serve` serves), redone only
# when one of its inputs changed: the client's sources, the protocol and the colour map tables it
# generates code from (web/src/gen/, never committed).
WEB_MODULES := web/node_modules/.package-lock.json
WEB_DIST    := web/dist/index.html
WEB_INPUTS  := $(shell find web/src web/test web/scripts -type f -not -path 'web/src/gen/*') web/index.html \
               web/package.json web/tsconfig.json web/vite.config.ts proto/vicinity.proto server/src/render/ColorMapTables.cpp
web: deps $(WEB_DIST)

$(WEB_MODULES): web/package-lock.json | deps
	@$(call timed,npm ci) (cd web && npm ci --no-audit --no-fund --loglevel=error)
	@touch $@

$(WEB_DIST): $(WEB_MODULES) $(WEB_INPUTS)
	@$(call timed,web build) (cd web && npm run --silent build)

# The most complete thing the project does so far: generate the demo scene, bake vicinity
# shading for a cut-away of it (once; under a minute on 2 cores), render that with shadows,
# edges and the baked textures, then serve the demo scene (with those textures for the cut-away)
# in the foreground until Ctrl-C; the server prints its URL. SERVE_LISTEN=HOST:PORT to move it.
# Its REST API loads scenes from build/demo/ and keeps bake jobs in build/demo-state/.
SERVE_LISTEN  ?= 127.0.0.1:8080
DEMO_CROP     := --crop-box -1,-1,-1,1,1,0.1
DEMO_TEXTURES := $(BUILD)/demo/fireball-cut-ao.exr
DEMO_IMAGE    := $(BUILD)/demo/fireball-cut.png
run: build
	@mkdir -p $(dir $(DEMO))
	@[ -f $(DEMO) ] || $(VICINITY) gen fireball -n 200000 -o $(DEMO)
	@$(VICINITY) info $(DEMO)
	@[ -f $(DEMO_TEXTURES) ] || $(VICINITY) bake $(DEMO) $(DEMO_CROP) -o $(DEMO_TEXTURES) --hidden-probe 4
	@$(VICINITY) render $(DEMO) $(DEMO_CROP) --textures $(DEMO_TEXTURES) -o $(DEMO_IMAGE) --attribute temperature \
	  --colormap coolwarm --log --ambient 0.5 --shadows --edges --edge-threshold 4 --supersample 2 --size 1280x720
	@echo "demo image: $(abspath $(DEMO_IMAGE))"
	@$(VICINITY) serve --scene $(DEMO) $(DEMO_CROP) --textures $(DEMO_TEXTURES) --listen $(SERVE_LISTEN) \
	  --data $(dir $(DEMO)) --state-dir $(BUILD)/demo-state

test: test-unit test-asan test-tsan test-integration test-web test-e2e test-load
	@echo "make test: all suites passed in $$(( $$(date +%s) - $(MAKE_START) )) s"

test-unit: build
	@$(call timed,ctest) (cd $(RELEASE) && ctest --output-on-failure -j $(JOBS))

test-asan: deps
	@$(call configure_sanitized,$(ASAN),address$(comma)undefined)
	@$(call timed,asan build) cmake --build $(ASAN) -j $(JOBS) --target $(notdir $(ASAN_TESTS))
	@for t in $(ASAN_TESTS); do \
	  echo "== $$t (address,undefined)"; \
	  $(call timed,asan $$t) ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 $(ASAN)/$$t --gtest_brief=1; \
	done

# The test binaries find the TSan oneTBB through their RUNPATH (so does libembree3: the loader
# takes the libtbb.so.12 the binary loaded first); the loop checks that each one does load it
# before running it, since Debian's would make every TBB task body look racy. halt_on_error:
# the first report fails the suite (exit code 66) instead of scrolling past. (Not named
# TSAN_OPTIONS: make would export it to every recipe when the environment has one.)
TSAN_RUN_OPTIONS := halt_on_error=1 second_deadlock_stack=1 suppressions=$(abspath server/tsan.supp)
test-tsan: deps
	@$(call timed,tsan tbb) deps/tsan-tbb.sh $(TSAN_TBB)
	@$(call configure_sanitized,$(TSAN),thread,-DCMAKE_EXE_LINKER_FLAGS="-Wl$(comma)-rpath$(comma)$(abspath $(TSAN_TBB))/lib")
	@$(call timed,tsan build) cmake --build $(TSAN) -j $(JOBS) --target $(notdir $(TSAN_TESTS))
	@for t in $(TSAN_TESTS); do \
	  echo "== $$t (thread)"; \
	  LD_TRACE_LOADED_OBJECTS=1 $(TSAN)/$$t | grep 'libtbb.so.12 => $(abspath $(TSAN_TBB))/lib/' >/dev/null \
	    || { echo "test-tsan: $$t does not load $(TSAN_TBB)/lib/libtbb.so.12"; exit 1; }; \
	  $(call timed,tsan $$t) TSAN_OPTIONS="$(TSAN_RUN_OPTIONS)" $(TSAN)/$$t --gtest_brief=1; \
	done

# PyPI test tools (schemathesis, for proto/openapi.yaml against the live server) in a virtual
# environment of Debian's python3 (python3-venv), exactly the pins of deps/python-test-requirements.txt;
# rebuilt when that file changes (the stamp is a copy of it). The tests themselves run on Debian's
# python3 and call the venv's `schemathesis` by path (VICINITY_VENV).
VENV       := $(BUILD)/venv
VENV_STAMP := $(VENV)/.installed-requirements.txt
venv: deps $(VENV_STAMP)

$(VENV_STAMP): deps/python-test-requirements.txt | deps
	@rm -rf $(VENV)
	@$(PYTHON) -m venv $(VENV)
	@$(call timed,venv pip install) $(VENV)/bin/pip install --quiet --disable-pip-version-check --no-input -r $<
	@cp $< $@

test-integration: build venv
	@$(call timed,integration) VICINITY_BIN=$(abspath $(VICINITY)) VICINITY_VENV=$(abspath $(VENV)) $(PYTHON) -m pytest -q --durations=15 tests/integration

# The browser client's unit tests (vitest: camera math, protocol, frame decoder).
test-web: $(WEB_MODULES)
	@$(call timed,vitest) (cd web && npm test --silent)

# The viewer in headless Chromium (Debian's) against the real server: tests/e2e/, screenshots in
# $(BUILD)/e2e-artifacts/.
E2E_SPECS := tests/e2e/viewer.test.mjs tests/e2e/rest.test.mjs tests/e2e/live.test.mjs tests/e2e/series.test.mjs
test-e2e: build
	@$(call timed,e2e) env VICINITY_BIN=$(abspath $(VICINITY)) node --test $(E2E_SPECS)

# Load tests (tests/load/, docs/LOADTEST.md): Locust (Debian's python3-locust) users against
# `vicinity serve` on a generated fireball, headless, with the report under build/loadtest/PROFILE/
# and a non-zero exit when an objective of tests/load/slo.toml is missed.
# PROFILE=smoke|standard|soak|stress; WORKERS=N drives it from a Locust master and N workers.
PROFILE ?= smoke
WORKERS ?= 0
loadtest: build
	@$(PYTHON) tests/load/run_profile.py --profile $(PROFILE) --workers $(WORKERS) --bin $(abspath $(VICINITY))

# In `make test` (about a minute): the load suite's unit tests, its SLO check against a server
# throttled to one render thread, then the smoke profile.
test-load: build
	@$(call timed,load pytest) env VICINITY_BIN=$(abspath $(VICINITY)) $(PYTHON) -m pytest -q tests/load
	@$(call timed,load smoke) $(PYTHON) tests/load/run_profile.py --profile smoke --bin $(abspath $(VICINITY))

bench: build
	@cmake --build $(RELEASE) -j $(JOBS) --target benchmarks
	@server/bench/run_bench.sh $(RELEASE) $(BUILD)/bench

# The container image (docker/Dockerfile) without a daemon or a registry (docker/README.md):
# debootstrap makes the Debian 12 bases from the archive apt uses (cached in build/image/, keyed
# by suite and archive date: docker/debootstrap-base.sh), buildah builds the Dockerfile on them
# (chroot isolation: no runc, no cgroups) into a storage of its own in build/image/storage-DRIVER:
# target runtime, then mpi on its cached layers. Needs root and the network (npm ci and apt-get
# run inside, as on a fresh machine). `make test-image` runs the image (tests/image/); CI
# (.ci/run) runs it after `make test`, then `make image-clean`.
IMAGE_DIR    := $(abspath $(BUILD))/image
IMAGE_SUITE  ?= bookworm
IMAGE_MIRROR ?= http://deb.debian.org/debian
IMAGE        ?= localhost/vicinity:latest
IMAGE_MPI    ?= localhost/vicinity-mpi:latest
# overlay: the kernel's overlayfs, each layer holds only what its step changed (1.7 GB after a
# cold build here); vfs copies the whole tree for every step (23 GB, and minutes of copying)
# but needs no overlay mounts, for machines that refuse them (docker/README.md).
IMAGE_STORAGE_DRIVER ?= overlay
IMAGE_STORAGE := $(IMAGE_DIR)/storage-$(IMAGE_STORAGE_DRIVER)
IMAGE_STORAGE_CONF := $(IMAGE_DIR)/storage-$(IMAGE_STORAGE_DRIVER).conf
# Every buildah call: docker/containers.conf (no raised rlimits: refused here) and that storage.
IMAGE_ENV    := CONTAINERS_CONF=$(abspath docker/containers.conf) CONTAINERS_STORAGE_CONF=$(IMAGE_STORAGE_CONF)
# Docker's image format: OCI's has no HEALTHCHECK.
BUILDAH_BUD  := nice -n 10 buildah bud --isolation chroot --layers --format docker \
                --ignorefile docker/Dockerfile.dockerignore -f docker/Dockerfile

$(IMAGE_STORAGE_CONF):
	@mkdir -p $(@D)
	@printf '[storage]\ndriver = "%s"\ngraphroot = "%s"\nrunroot = "%s"\n' \
	  $(IMAGE_STORAGE_DRIVER) $(IMAGE_STORAGE) $(IMAGE_DIR)/run-$(IMAGE_STORAGE_DRIVER) > $@

image: deps $(IMAGE_STORAGE_CONF)
	@start=$$(date +%s); \
	bases=$$($(IMAGE_ENV) docker/debootstrap-base.sh $(IMAGE_DIR) $(IMAGE_SUITE) $(IMAGE_MIRROR)); \
	set -- $$bases; \
	echo "make image: bases ready after $$(( $$(date +%s) - start )) s"; \
	for target in runtime mpi; do \
	  tag=$$([ $$target = mpi ] && echo $(IMAGE_MPI) || echo $(IMAGE)); \
	  echo "make image: $$tag (target $$target) on $$1 and $$2 (build/image/build-$$target.log)"; \
	  $(IMAGE_ENV) $(BUILDAH_BUD) --build-arg BASE_IMAGE=$$1 --build-arg RUNTIME_BASE_IMAGE=$$2 \
	    --target $$target -t $$tag . > $(IMAGE_DIR)/build-$$target.log 2>&1 \
	    || { tail -n 30 $(IMAGE_DIR)/build-$$target.log; echo "make image: buildah failed: $(IMAGE_DIR)/build-$$target.log"; exit 1; }; \
	  echo "make image: $$tag done after $$(( $$(date +%s) - start )) s"; \
	done; \
	for tag in $(IMAGE) $(IMAGE_MPI); do $(IMAGE_ENV) buildah images --format '{{.Name}}:{{.Tag}} {{.Size}}' $$tag; done; \
	echo "make image: $$(( $$(date +%s) - start )) s, storage $$(du -sxh $(IMAGE_STORAGE) | cut -f1) ($(IMAGE_STORAGE_DRIVER))"

test-image: build image
	@$(call timed,test-image) $(IMAGE_ENV) VICINITY_BIN=$(abspath $(VICINITY)) VICINITY_IMAGE=$(IMAGE) \
	  VICINITY_IMAGE_MPI=$(IMAGE_MPI) $(PYTHON) -m pytest -q tests/image

# buildah's storage of `make image` deleted (CI's last step: the next fresh clone builds its own),
# its containers and overlay mounts first; the debootstrap tarballs and build logs stay.
# (build/image/storage, run and storage.conf: the vfs layout before 2026-12-21, where a checkout has it.)
image-clean:
	@for conf in $(IMAGE_DIR)/storage-*.conf; do \
	  [ -f "$$conf" ] || continue; \
	  CONTAINERS_CONF=$(abspath docker/containers.conf) CONTAINERS_STORAGE_CONF=$$conf buildah rm --all > /dev/null || true; \
	done
	@awk -v d=$(IMAGE_DIR)/ 'index($$2, d) == 1 { print $$2 }' /proc/mounts | sort -r | xargs -r umount
	@rm -rf $(IMAGE_DIR)/storage-* $(IMAGE_DIR)/run-* $(IMAGE_DIR)/storage $(IMAGE_DIR)/run $(IMAGE_DIR)/storage.conf
	@echo "make image-clean: $(IMAGE_DIR)/storage-* removed; $$(df -h --output=avail $(IMAGE_DIR) | tail -1 | tr -d ' ') free"

clean:
	rm -rf $(BUILD) web/dist web/src/gen
