# damperctl: `make run` (the thesis scenarios through firmware and simulator) and `make test`.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
SITE := $(VENV)/lib/python3.11/site-packages
LCM_GEN := $(VENV)/bin/lcm-gen
BUILD := build
CMAKE_BUILD := $(BUILD)/cmake
LCMGEN_DIR := $(BUILD)/lcmgen
JOBS ?= 2
NETNS := scripts/netns-run

.PHONY: all venv deps lcmgen gains build test run bench clean help asan fuzz
all: build

help:
	@echo "make run    - run the default scenarios through firmware + simulator, print the metrics table"
	@echo "make test   - every test (host pytest, firmware CMocka, sim GoogleTest, closed loop over LCM)"
	@echo "make gains  - synthesize designs, write firmware/gen/*.h and sim/plants/*.json"
	@echo "make bench  - SIL rate over LCM and in-process, LCM round trip -> out/bench/sil_rate.json; sweep rate -> sweep_rate.json"
	@echo "make sweep  - robustness sweep sweeps/quarter_robust.yaml on Dask -> out/sweeps/quarter_robust/ (docs/SWEEPS.md)"
	@echo "make fuzz   - every libFuzzer harness (tests/fuzz) for FUZZ_SECONDS (default 300) each, in build/asan"
	@echo "make build  - firmware and simulator (CMake in build/cmake)"
	@echo "make spy    - lcm-spy with the project types on LCM_URL (SPY_WITH=\"cmd\" runs beside it)"
	@echo "make golden - regenerate the golden logs tests/golden/*.lcmlog (after the designs change)"
	@echo "make flash  - Cortex-M4F (STM32F407) image with size report; make pil - that code under QEMU in the loop"

$(VENV)/.stamp: requirements.txt pyproject.toml
	@command -v python3 >/dev/null || { echo "python3 (>= 3.10) is needed"; exit 1; }
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check -r requirements.txt
	$(VENV)/bin/pip install -q --disable-pip-version-check --no-deps -e .
	touch $@
venv: $(VENV)/.stamp

$(BUILD)/.deps-stamp: scripts/setup-deps.sh
	scripts/setup-deps.sh
	@mkdir -p $(BUILD) && touch $@
deps: $(BUILD)/.deps-stamp

LCM_TYPES := $(wildcard lcmtypes/*.lcm)
$(LCMGEN_DIR)/.stamp: $(LCM_TYPES) $(VENV)/.stamp
	rm -rf $(LCMGEN_DIR) && mkdir -p $(LCMGEN_DIR)/c $(LCMGEN_DIR)/cpp $(LCMGEN_DIR)/py
	$(LCM_GEN) -c --c-no-pubsub --c-cpath $(LCMGEN_DIR)/c --c-hpath $(LCMGEN_DIR)/c \
	  -x --cpp-std c++11 --cpp-hpath $(LCMGEN_DIR)/cpp -p --ppath $(LCMGEN_DIR)/py $(LCM_TYPES)
	touch $@
lcmgen: $(LCMGEN_DIR)/.stamp

GAIN_INPUTS := $(wildcard params/*.yaml designs/*.yaml) $(shell find host/damperctl -name '*.py' 2>/dev/null)
firmware/gen/.stamp: $(GAIN_INPUTS) $(VENV)/.stamp
	$(PY) -m damperctl gains
	touch $@
gains: $(VENV)/.stamp
	$(PY) -m damperctl gains
	@touch firmware/gen/.stamp

$(CMAKE_BUILD)/.configured: CMakeLists.txt $(BUILD)/.deps-stamp $(LCMGEN_DIR)/.stamp firmware/gen/.stamp
	cmake -S . -B $(CMAKE_BUILD) -DCMAKE_BUILD_TYPE=Release \
	  -DLCM_INCLUDE_DIR=$(abspath $(SITE)/include) -DLCM_LIBRARY=$(abspath $(SITE)/lib/liblcm.so) \
	  -DLCMGEN_DIR=$(abspath $(LCMGEN_DIR)) -DFW_GEN_DIR=$(abspath firmware/gen) >/dev/null
	touch $@
build: $(CMAKE_BUILD)/.configured
	cmake --build $(CMAKE_BUILD) -j $(JOBS)

test: build asan
	cd $(CMAKE_BUILD) && ctest --output-on-failure -j $(JOBS)
	$(NETNS) $(PY) -m pytest -q tests/host tests/integration tests/flash
	scripts/fuzz-run $(ASAN_BUILD) $(FUZZ_TEST_SECONDS) $(PY)
	cd $(ASAN_BUILD) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS) -E '$(ASAN_CTEST_EXCLUDE)'

# --- sanitizers and fuzzing (issue 11): clang, ASan + UBSan, libFuzzer in a second build folder -------
ASAN_BUILD := $(BUILD)/asan
FUZZ_SECONDS ?= 300
FUZZ_TEST_SECONDS ?= 5
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:exitcode=86 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# not under the sanitizers: the Cortex-M builds and QEMU (target code, not host code)
ASAN_CTEST_EXCLUDE := fw_core_cortex_m4|fw_target_
$(ASAN_BUILD)/.configured: CMakeLists.txt $(BUILD)/.deps-stamp $(LCMGEN_DIR)/.stamp firmware/gen/.stamp
	CC=clang CXX=clang++ cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDAMPERCTL_SANITIZE=ON \
	  -DLCM_INCLUDE_DIR=$(abspath $(SITE)/include) -DLCM_LIBRARY=$(abspath $(SITE)/lib/liblcm.so) \
	  -DLCMGEN_DIR=$(abspath $(LCMGEN_DIR)) -DFW_GEN_DIR=$(abspath firmware/gen) >/dev/null
	touch $@
asan: $(ASAN_BUILD)/.configured
	cmake --build $(ASAN_BUILD) -j $(JOBS)
fuzz: asan
	scripts/fuzz-run $(ASAN_BUILD) $(FUZZ_SECONDS) $(PY)

# RUN_ARGS: --resume keeps cases whose log, metrics and inputs are unchanged; `make run RUN_ARGS=` runs all again
RUN_ARGS ?= --resume
run: build
	$(NETNS) $(PY) -m damperctl run --default $(RUN_ARGS); rc=$$?; $(PY) -m damperctl run-report || rc=1; exit $$rc

bench: build
	$(NETNS) $(PY) -m damperctl bench
	$(PY) -m damperctl sweep-bench
	$(MAKE) --no-print-directory bench-target

# --- lcm-spy (issue 6): the lcm-gen Java classes of lcmtypes/ in a jar, lcm-spy on LCM_URL -------------
# make spy [LCM_URL=udpm://239.255.76.67:7667?ttl=0] [SPY_WITH="command run beside it"] [SPY_ARGS=...]
# LCM runs inside scripts/netns-run (a private namespace): lcm-spy sees what SPY_WITH runs there.
# Headless: xvfb-run -a -s "-screen 0 1360x850x24" make spy ... (docs/LCM_TOOLS.md).
LCM_URL ?= udpm://239.255.76.67:7667?ttl=0
LCM_JAVA := $(SITE)/share/java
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

clean:
	rm -rf $(BUILD) out firmware/gen sim/plants

# --- flash build (issue 5): Cortex-M4F images, CAN, processor-in-the-loop, target cost ----------------
FW_TARGET := $(CMAKE_BUILD)/fw_target
fw-target: $(CMAKE_BUILD)/.configured
	@command -v arm-none-eabi-gcc >/dev/null || { echo "arm-none-eabi-gcc missing: scripts/setup-deps.sh"; exit 1; }
	cmake --build $(CMAKE_BUILD) --target damperctl_fw_target -j $(JOBS)
flash: fw-target
	$(PY) firmware/target/tools/size_report.py --json $(FW_TARGET)/size_report.json \
	  $(FW_TARGET)/damperctl_stm32f407.elf $(FW_TARGET)/damperctl_mps2_pil.elf
	@echo "flash image (STM32F407VG): $(FW_TARGET)/damperctl_stm32f407.{elf,bin,map}"
pil: build
	$(NETNS) $(PY) -m damperctl.sil.pil
bench-target: fw-target
	$(PY) firmware/target/tools/target_cost.py
.PHONY: fw-target flash pil bench-target
