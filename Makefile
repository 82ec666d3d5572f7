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

.PHONY: all venv deps lcmgen gains build test test-host test-c run bench clean help
all: build

help:
	@echo "make run    - run the default scenarios through firmware + simulator, print the metrics table"
	@echo "make test   - every test (host pytest, firmware CMocka, sim GoogleTest, closed loop over LCM)"
	@echo "make gains  - synthesize designs, write firmware/gen/*.h and sim/plants/*.json"
	@echo "make bench  - SIL rate over LCM and in-process, LCM round trip -> out/bench/sil_rate.json"
	@echo "make build  - firmware and simulator (CMake in build/cmake)"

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

test: build
	cd $(CMAKE_BUILD) && ctest --output-on-failure -j $(JOBS)
	$(NETNS) $(PY) -m pytest -q tests/host tests/integration

run: build
	$(NETNS) $(PY) -m damperctl run --default

bench: build
	$(NETNS) $(PY) -m damperctl bench

clean:
	rm -rf $(BUILD) out firmware/gen sim/plants
