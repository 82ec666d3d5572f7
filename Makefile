# damperctl: `make run` (the thesis scenarios through firmware and simulator) and `make test`.
SHELL := /bin/bash
# no "Entering/Leaving directory" from the make that cmake --build runs
MAKEFLAGS += --no-print-directory
VENV := .venv
PY := $(VENV)/bin/python
# the lcm wheel's prefix (its site-packages folder: lib/liblcm.so, lib/lcm/cmake/lcmConfig.cmake,
# share/java), asked from the venv's Python when a recipe needs it: no Python version written here
LCM_PREFIX = $(shell $(PY) -c 'import lcm, pathlib; print(pathlib.Path(lcm.__file__).resolve().parents[1])')
LCM_GEN := $(VENV)/bin/lcm-gen
BUILD := build
CMAKE_BUILD := $(BUILD)/cmake
# CMakePresets.json: dev = Release, every warning an error
CMAKE_PRESET ?= dev
LCMGEN_DIR := $(BUILD)/lcmgen
JOBS ?= 2
NETNS := scripts/netns-run
# one progress line per step
STEP := @printf '%-13s %s\n'

.PHONY: all venv deps lcmgen gains gains-check build test test-fast lint docs run bench clean help asan fuzz
all: build

help:
	@echo "make run    - run the default scenarios through firmware + simulator, print the metrics table"
	@echo "make test   - every test (host pytest, firmware CMocka, sim GoogleTest, closed loop over LCM)"
	@echo "make test-fast - host unit tests (pytest tests/host), firmware (CMocka) and sim (GoogleTest) unit tests: no ASan, no QEMU, no closed loop"
	@echo "make lint   - ruff check, ruff format --check, mypy (public API), clang-format check and clang-tidy on firmware/core"
	@echo "make docs   - the documentation site (mkdocs build --strict -> build/site)"
	@echo "make gains  - bring firmware/gen/*.h and sim/plants/*.json up to date (committed: a file whose inputs are unchanged is kept)"
	@echo "make gains-check - synthesize every design afresh on this machine, compare with the shipped headers -> out/gains_check.json"
	@echo "make bench  - SIL rate over LCM and in-process, LCM round trip -> out/bench/sil_rate.json; sweep rate -> sweep_rate.json"
	@echo "make sweep  - robustness sweep sweeps/quarter_robust.yaml on Dask -> out/sweeps/quarter_robust/ (docs/SWEEPS.md)"
	@echo "make suite  - benchmark suite suites/default.yaml on Dask -> out/suite/default/ leaderboard (docs/SUITE.md)"
	@echo "make fuzz   - every libFuzzer harness (tests/fuzz) for FUZZ_SECONDS (default 300) each, and on to FUZZ_MIN_EXECS (1e6) executions, in build/asan"
	@echo "make build  - firmware, simulator, SIL (cmake --preset dev in build/cmake)"
	@echo "make spy    - lcm-spy with the project types on LCM_URL (SPY_WITH=\"cmd\" runs beside it)"
	@echo "make golden - regenerate the golden logs tests/golden/*.lcmlog (after the designs change)"
	@echo "make flash  - Cortex-M4F (STM32F407) image with size report; make pil - that code under QEMU in the loop"
	@echo "make check-install - pip install . into a fresh venv, damperctl --version and design (CI)"
	@echo "make check-cmake   - the stand-alone CMake build of a fresh folder, only the lcm prefix given (CI)"
	@echo "(make quiet: one line per step, tool output in build/*.log; CMAKE_PRESET=default: warnings not errors)"

$(VENV)/.stamp: requirements.txt pyproject.toml
	@command -v python3 >/dev/null || { echo "python3 (>= 3.10) is needed"; exit 1; }
	$(STEP) '[venv]' '$(VENV): pip install -r requirements.txt (pinned) and the damperctl package'
	@python3 -m venv $(VENV)
	@$(VENV)/bin/pip install -q --disable-pip-version-check -r requirements.txt
	@$(VENV)/bin/pip install -q --disable-pip-version-check --no-deps -e .
	@touch $@
venv: $(VENV)/.stamp

$(BUILD)/.deps-stamp: scripts/setup-deps.sh
	$(STEP) '[deps]' 'Debian packages (scripts/setup-deps.sh)'
	@scripts/setup-deps.sh
	@mkdir -p $(BUILD) && touch $@
deps: $(BUILD)/.deps-stamp

# Python bindings for the host (build/lcmgen/py); the C bindings are made by CMake (lcm_wrap_types)
LCM_TYPES := $(wildcard lcmtypes/*.lcm)
$(LCMGEN_DIR)/.stamp: $(LCM_TYPES) $(VENV)/.stamp
	$(STEP) '[lcmgen]' 'lcm-gen -p lcmtypes/*.lcm -> $(LCMGEN_DIR)/py'
	@rm -rf $(LCMGEN_DIR)/py && mkdir -p $(LCMGEN_DIR)/py
	@$(LCM_GEN) -p --ppath $(LCMGEN_DIR)/py $(LCM_TYPES)
	@touch $@
lcmgen: $(LCMGEN_DIR)/.stamp

GAIN_INPUTS := $(wildcard params/*.yaml designs/*.yaml) $(shell find host/damperctl -name '*.py' 2>/dev/null)
define run_gains
	$(STEP) '[gains]' 'damperctl gains -> firmware/gen/, sim/plants/ (log: $(BUILD)/gains.log)'
	@mkdir -p $(BUILD) && $(PY) -m damperctl gains >$(BUILD)/gains.log 2>&1 || { cat $(BUILD)/gains.log; exit 1; }
	@touch firmware/gen/.stamp
endef
firmware/gen/.stamp: $(GAIN_INPUTS) $(VENV)/.stamp
	$(run_gains)
gains: $(VENV)/.stamp
	$(run_gains)
gains-check: $(VENV)/.stamp
	$(STEP) '[gains-check]' 'damperctl gains --check --json out/gains_check.json'
	@$(PY) -m damperctl gains --check --json out/gains_check.json

$(CMAKE_BUILD)/.configured: CMakeLists.txt CMakePresets.json $(BUILD)/.deps-stamp $(VENV)/.stamp firmware/gen/.stamp
	$(STEP) '[configure]' 'cmake --preset $(CMAKE_PRESET) -B $(CMAKE_BUILD) -DCMAKE_PREFIX_PATH=<lcm wheel> (log: $(BUILD)/configure.log)'
	@cmake --preset $(CMAKE_PRESET) -S . -B $(CMAKE_BUILD) -DCMAKE_PREFIX_PATH=$(LCM_PREFIX) \
	  -DDAMPERCTL_PYTHON=$(abspath $(PY)) >$(BUILD)/configure.log 2>&1 || { cat $(BUILD)/configure.log; exit 1; }
	@touch $@
build: $(CMAKE_BUILD)/.configured $(LCMGEN_DIR)/.stamp
	$(STEP) '[build]' 'cmake --build $(CMAKE_BUILD) -j $(JOBS) (log: $(BUILD)/build.log)'
	@cmake --build $(CMAKE_BUILD) -j $(JOBS) >$(BUILD)/build.log 2>&1 || \
	  { grep -E -B2 -A8 'error|Error [0-9]' $(BUILD)/build.log | head -120; echo "build failed: $(BUILD)/build.log"; exit 1; }
	@grep -E 'warning:' $(BUILD)/build.log | sort -u || true

test: build asan
	$(STEP) '[ctest]' 'firmware (CMocka), sim (GoogleTest), CLI, golden replay, flash, stand-alone CMake'
	@cd $(CMAKE_BUILD) && ctest --output-on-failure -j $(JOBS)
	$(STEP) '[pytest]' 'tests/host tests/integration tests/flash'
	@$(NETNS) $(PY) -m pytest -q tests/host tests/integration tests/flash
	$(STEP) '[notebooks]' 'examples/*.ipynb executed (nbmake)'
	@$(PY) -m pytest -q --nbmake examples
	$(STEP) '[docs]' 'mkdocs build --strict (the site, the API reference from the docstrings)'
	@NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict -q -d $(BUILD)/site
	$(STEP) '[fuzz]' 'every libFuzzer harness for $(FUZZ_TEST_SECONDS) s ($(ASAN_BUILD))'
	@scripts/fuzz-run $(ASAN_BUILD) $(FUZZ_TEST_SECONDS) $(PY)
	$(STEP) '[ctest-asan]' 'the ctest suite again under ASan + UBSan ($(ASAN_BUILD))'
	@cd $(ASAN_BUILD) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS) -E '$(ASAN_CTEST_EXCLUDE)'

# the fast tier: unit tests only (no ASan tree, no Cortex-M / QEMU, no closed loop over LCM, no
# stand-alone CMake); a few minutes on 2 cores once built
FAST_CTEST_EXCLUDE := fw_core_cortex_m4|fw_target_|fw_can_|fw_socketcan|cmake_standalone|sim_lockstep_lcm|fw_realtime_latency
# the four slowest host tests (whole-tree synthesis and tuning, 2 min of the tier) run in `make test` only
FAST_PYTEST_SKIP := not asan and not test_gains_byte_identical_and_stamped and not test_tune_prints_rounded_values \
  and not test_synthesis_and_realization_do_not_flip_with_blas and not test_gains_check_tells_a_changed_header
test-fast: build
	$(STEP) '[ctest]' 'firmware (CMocka) and sim (GoogleTest) unit tests, CLI checks (no QEMU, no ASan)'
	@cd $(CMAKE_BUILD) && $(abspath $(NETNS)) ctest --output-on-failure -j $(JOBS) -E '$(FAST_CTEST_EXCLUDE)'
	$(STEP) '[pytest]' 'tests/host (not the slow-marked modules, the ASan variants, the four whole-tree synthesis tests)'
	@$(NETNS) $(PY) -m pytest -q tests/host -m 'not slow' -k '$(FAST_PYTEST_SKIP)'

# --- lint: ruff, mypy (the public API), clang-format and clang-tidy (firmware/core) ----------------------
FW_CORE_SRC := $(wildcard firmware/core/*.c firmware/core/*.h auth/*.c auth/*.h)
# LINT_FORMAT=0: report, do not fail on, files ruff format would change (until the tree's format pass)
LINT_FORMAT ?= 1
# CLANG_FORMAT_STRICT= (empty): report clang-format differences without failing
CLANG_FORMAT_STRICT ?= 1
lint: $(VENV)/.stamp $(LCMGEN_DIR)/.stamp
	$(STEP) '[ruff]' 'ruff check (pyproject.toml [tool.ruff])'
	@$(VENV)/bin/ruff check -q .
	$(STEP) '[mypy]' 'the public API (pyproject.toml [tool.mypy])'
	@$(VENV)/bin/mypy
	$(STEP) '[clang-format]' 'firmware/core (.clang-format; CLANG_FORMAT_STRICT=1 fails on a difference)'
	@n=0; for f in $(FW_CORE_SRC); do clang-format $$f | cmp -s $$f - || { n=$$((n+1)); echo "  differs: $$f"; }; done; \
	  if [ $$n -gt 0 ]; then echo "clang-format: $$n files of firmware/core differ from .clang-format (format pass: clang-format -i firmware/core/*.[ch])"; \
	  [ -z "$(CLANG_FORMAT_STRICT)" ] || exit 1; fi
	$(STEP) '[clang-tidy]' 'firmware/core (.clang-tidy)'
	@clang-tidy --quiet $(filter %.c,$(FW_CORE_SRC)) -- -std=c99 -Ifirmware/core -Iauth -Ifirmware/gen >$(BUILD)/clang-tidy.log 2>&1 || \
	  { cat $(BUILD)/clang-tidy.log; exit 1; }
	$(STEP) '[ruff-format]' 'ruff format --check (list: $(BUILD)/ruff-format.log; fix: ruff format .)'
	@mkdir -p $(BUILD) && $(VENV)/bin/ruff format --check . >$(BUILD)/ruff-format.log 2>&1 || \
	  { tail -1 $(BUILD)/ruff-format.log; [ "$(LINT_FORMAT)" = 0 ] && echo "(LINT_FORMAT=0: not failing)" || exit 1; }

# --- docs: mkdocs-material site with the API reference from the docstrings (mkdocstrings) ------------------
docs: $(VENV)/.stamp
	$(STEP) '[docs]' 'mkdocs build --strict -> $(BUILD)/site (mkdocs.yml)'
	@NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict -q -d $(BUILD)/site

# --- sanitizers and fuzzing (issue 11): clang, ASan + UBSan, libFuzzer in a second build folder -------
ASAN_BUILD := $(BUILD)/asan
FUZZ_SECONDS ?= 300
FUZZ_TEST_SECONDS ?= 5
FUZZ_MIN_EXECS ?= 1000000
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:exitcode=86 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# not under the sanitizers: the Cortex-M builds and QEMU (target code, not host code), and the
# stand-alone CMake check (it configures its own gcc build)
ASAN_CTEST_EXCLUDE := fw_core_cortex_m4|fw_target_|cmake_standalone
$(ASAN_BUILD)/.configured: CMakeLists.txt CMakePresets.json $(BUILD)/.deps-stamp $(VENV)/.stamp $(LCMGEN_DIR)/.stamp firmware/gen/.stamp
	$(STEP) '[configure]' 'clang, ASan + UBSan: cmake --preset $(CMAKE_PRESET) -B $(ASAN_BUILD) -DDAMPERCTL_SANITIZE=ON (log: $(BUILD)/configure-asan.log)'
	@CC=clang CXX=clang++ cmake --preset $(CMAKE_PRESET) -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DDAMPERCTL_SANITIZE=ON -DCMAKE_PREFIX_PATH=$(LCM_PREFIX) -DDAMPERCTL_PYTHON=$(abspath $(PY)) \
	  >$(BUILD)/configure-asan.log 2>&1 || { cat $(BUILD)/configure-asan.log; exit 1; }
	@touch $@
asan: $(ASAN_BUILD)/.configured
	$(STEP) '[build-asan]' 'cmake --build $(ASAN_BUILD) -j $(JOBS) (log: $(BUILD)/build-asan.log)'
	@cmake --build $(ASAN_BUILD) -j $(JOBS) >$(BUILD)/build-asan.log 2>&1 || \
	  { grep -E -B2 -A8 'error|Error [0-9]' $(BUILD)/build-asan.log | head -120; echo "build failed: $(BUILD)/build-asan.log"; exit 1; }
	@grep -E 'warning:' $(BUILD)/build-asan.log | sort -u || true
fuzz: asan
	scripts/fuzz-run $(ASAN_BUILD) $(FUZZ_SECONDS) $(PY) $(FUZZ_MIN_EXECS)

# CI (.ci/run): pip install . into a fresh venv (the dependencies pyproject.toml declares), then
# damperctl --version and damperctl design from the project folder; and the full stand-alone CMake
# build of a fresh folder with only the lcm prefix given.
check-install: $(VENV)/.stamp
	$(STEP) '[check-install]' 'pip install . into a fresh venv; damperctl --version / design'
	@DAMPERCTL_CHECK_INSTALL=1 $(PY) -m pytest -q tests/install
check-cmake: $(VENV)/.stamp firmware/gen/.stamp $(BUILD)/.deps-stamp
	$(STEP) '[check-cmake]' 'cmake -S . -B $(BUILD)/cmake-standalone -DCMAKE_PREFIX_PATH=<lcm wheel>; full build'
	@sh tests/cmake/standalone.sh $(CURDIR) $(CURDIR)/$(BUILD)/cmake-standalone $(LCM_PREFIX)
.PHONY: check-install check-cmake

# RUN_ARGS: --resume keeps cases whose log, metrics and inputs are unchanged; `make run RUN_ARGS=` runs all again
RUN_ARGS ?= --resume
run: build
	@$(NETNS) $(PY) -m damperctl run --default $(RUN_ARGS); rc=$$?; $(PY) -m damperctl run-report || rc=1; exit $$rc

bench: build
	$(NETNS) $(PY) -m damperctl bench
	$(PY) -m damperctl sweep-bench
	$(MAKE) --no-print-directory bench-target

# --- lcm-spy (issue 6): the lcm-gen Java classes of lcmtypes/ in a jar, lcm-spy on LCM_URL -------------
# make spy [LCM_URL=udpm://239.255.76.67:7667?ttl=0] [SPY_WITH="command run beside it"] [SPY_ARGS=...]
# LCM runs inside scripts/netns-run (a private namespace): lcm-spy sees what SPY_WITH runs there.
# Headless: xvfb-run -a -s "-screen 0 1360x850x24" make spy ... (docs/LCM_TOOLS.md).
LCM_URL ?= udpm://239.255.76.67:7667?ttl=0
LCM_JAVA = $(LCM_PREFIX)/share/java
SPY_JAR := $(LCMGEN_DIR)/damperctl_msgs.jar
SPY_PROBE_JAR := $(LCMGEN_DIR)/damperctl_spy_probe.jar
$(SPY_JAR): $(LCMGEN_DIR)/.stamp
	rm -rf $(LCMGEN_DIR)/java && mkdir -p $(LCMGEN_DIR)/java/src $(LCMGEN_DIR)/java/classes
	$(LCM_GEN) -j --jpath $(LCMGEN_DIR)/java/src $(LCM_TYPES)
	javac -nowarn -cp $(LCM_JAVA)/lcm.jar -d $(LCMGEN_DIR)/java/classes $$(find $(LCMGEN_DIR)/java/src -name '*.java')
	jar cf $@ -C $(LCMGEN_DIR)/java/classes .
$(SPY_PROBE_JAR): tools/spy/SpyProbe.java $(SPY_JAR)
	rm -rf $(LCMGEN_DIR)/java/probe && mkdir -p $(LCMGEN_DIR)/java/probe
	javac -nowarn -cp $(LCM_JAVA)/lcm.jar -d $(LCMGEN_DIR)/java/probe tools/spy/SpyProbe.java
	jar cf $@ -C $(LCMGEN_DIR)/java/probe .
spy-jar: $(SPY_JAR) $(SPY_PROBE_JAR)
spy: spy-jar
	$(NETNS) scripts/spy --lcm-url '$(LCM_URL)' $(SPY_ARGS) $(if $(SPY_WITH),-- $(SPY_WITH))

# --- golden logs (issue 6): tests/golden/*.lcmlog, regenerate when the designs change ------------------
golden: build
	$(NETNS) $(PY) -m damperctl golden --update
.PHONY: spy spy-jar golden

# --- robustness sweeps (issue 10): sweeps/*.yaml on Dask; docs/SWEEPS.md ----------------------------
# make sweep [SWEEP=sweeps/quarter_robust.yaml] [SWEEP_ARGS="--workers 2 | --scheduler tcp://HOST:PORT | --resume"]
SWEEP ?= sweeps/quarter_robust.yaml
sweep: build
	$(PY) -m damperctl sweep $(SWEEP) $(SWEEP_ARGS)
.PHONY: sweep

# --- benchmark suite (issue 24): suites/*.yaml on Dask -> out/suite/<name>/; docs/SUITE.md --------
# make suite [SUITE=suites/default.yaml] [SUITE_ARGS="--workers 2 | --scheduler tcp://HOST:PORT | --estimate"]
SUITE ?= suites/default.yaml
suite: build
	$(PY) -m damperctl suite $(SUITE) $(SUITE_ARGS)
.PHONY: suite

clean:
	rm -rf $(BUILD) out firmware/gen/.stamp   # firmware/gen and sim/plants are committed (shipped controllers)

# --- flash build (issue 5): Cortex-M4F images, CAN, processor-in-the-loop, target cost ----------------
FW_TARGET := $(CMAKE_BUILD)/fw_target
fw-target: $(CMAKE_BUILD)/.configured
	@command -v arm-none-eabi-gcc >/dev/null || { echo "arm-none-eabi-gcc missing: scripts/setup-deps.sh"; exit 1; }
	cmake --build $(CMAKE_BUILD) --target damperctl_fw_target -j $(JOBS)
flash: fw-target
	$(PY) firmware/target/tools/size_report.py --json $(FW_TARGET)/size_report.json \
	  $(FW_TARGET)/damperctl_stm32f407.elf $(FW_TARGET)/damperctl_mps2_pil.elf
	@echo "flash image (STM32F407VG): $(FW_TARGET)/damperctl_stm32f407.{elf,bin,map}"
# PIL_SCENARIO: the scenario run with the PIL image in the loop (e.g. scenarios/full_car_hinf.yaml)
PIL_SCENARIO ?= scenarios/quarter_hinf.yaml
# PIL_CASES: the cases on the target (default the passive car and the thesis controller; the
# realistic-actuator cases run the same firmware core with other gains: PIL_CASES= runs every case)
PIL_CASES ?= passive,hinf
pil: build
	$(NETNS) $(PY) -m damperctl.sil.pil --scenario $(PIL_SCENARIO) $(if $(PIL_CASES),--cases $(PIL_CASES))
bench-target: fw-target
	$(PY) firmware/target/tools/target_cost.py
.PHONY: fw-target flash pil bench-target
