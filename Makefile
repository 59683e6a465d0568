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
SCENARIO ?= urban_intersection
SEED ?= 1
DURATION ?= 20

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

# make scenario SCENARIO=<preset> SEED=<n> OUT=<bag> [DURATION=<s>] [LIDAR=hdl64|argoverse]
SCENARIO_BAG = $(if $(filter $(ROOT)/output,$(OUT)),$(OUT)/$(SCENARIO)-$(SEED).bag,$(OUT))
scenario: build
	@mkdir -p $(dir $(SCENARIO_BAG))
	@$(ENV) rosrun lidar_tracking make_scenario --preset $(SCENARIO) --seed $(SEED) --duration $(DURATION) \
	  --out $(SCENARIO_BAG) $(if $(LIDAR),--lidar $(LIDAR),)

clean:
	rm -rf $(WS) $(OUT)

# --- benchmark (issue 4) ---
# make bench [DATA=<kitti tracking dir>] [SEQ=0000] [PCL_EVERY=10] [BENCH_OUT=<dir>]
# Our stages vs PCL SACSegmentation + EuclideanClusterExtraction vs scikit-learn DBSCAN on real
# KITTI sweeps, plus the scaling run (plot in BENCH_OUT); last line of output is one JSON object.
DATA ?= $(ROOT)/../shared/data/kitti_tracking_0000
SEQ ?= 0000
PCL_EVERY ?= 10
BENCH_OUT ?= $(OUT)/bench
.PHONY: bench bench-data
bench-data:
	@test -d "$(DATA)/velodyne" || { echo "bench: no KITTI data at DATA=$(DATA) (expected $(DATA)/velodyne/$(SEQ)/*.bin); pass DATA=<kitti tracking dir>"; exit 2; }
bench: bench-data build
	@$(ENV) python3 scripts/bench.py --data "$(DATA)" --seq $(SEQ) --ws "$(WS)" --out "$(BENCH_OUT)" --pcl-every $(PCL_EVERY)
