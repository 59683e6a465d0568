# lidar_tracking front door. Every target installs what is missing and builds first.
#   make demo    run the pipeline headless on the default generated scenario
#   make test    every gtest and rostest; non-zero exit on any failure
SHELL := /bin/bash
ROOT := $(CURDIR)
WS ?= $(ROOT)/.ws
OUT ?= $(ROOT)/output
JOBS ?= 2
# Debian's ROS Python lives under /usr/bin/python3; a pyenv python first on PATH breaks catkin.
export PATH := /usr/bin:$(PATH)
ENV := source $(WS)/devel/setup.bash &&

.PHONY: deps build demo test scenario clean

deps:
	@bash scripts/install_deps.sh

$(WS)/src/lidar_tracking:
	@mkdir -p $(WS)/src
	@ln -sfn $(ROOT) $(WS)/src/lidar_tracking

build: deps $(WS)/src/lidar_tracking
	@cd $(WS) && catkin_make -DCMAKE_BUILD_TYPE=Release -DCATKIN_ENABLE_TESTING=ON -j$(JOBS) \
	  > $(WS)/build.log 2>&1 || { tail -60 $(WS)/build.log; echo "build failed: full log in $(WS)/build.log"; exit 1; }
	@echo "build: ok ($(WS))"

demo: build
	@$(ENV) bash scripts/run_demo.sh "$(OUT)/demo"

test: build
	@$(ENV) bash scripts/run_tests.sh "$(WS)"

clean:
	rm -rf $(WS) $(OUT)
