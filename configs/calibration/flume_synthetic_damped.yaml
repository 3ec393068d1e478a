# yaml-language-server: $schema=../schema/calibration.schema.json
# The synthetic design with the simulator's default roll and pitch damping (zeta = 0.1) switched into the case's
# model: the design of the time-domain trials (bench/bench_calibration.py, `auh calibrate simulate`), whose runs
# must settle, and which hide one effect in a vehicle that is already damped.
base: flume_synthetic.yaml
name: flume_synthetic_damped
description: >-
  The synthetic design (flume_synthetic.yaml) with linear roll and pitch damping at 0.1 of critical, the default
  simulation config's (configs/sim/default.yaml), part of the model.
effects:
  - {id: roll_linear_damping, parameters: {damping_ratio: 0.1}}
  - {id: pitch_linear_damping, parameters: {damping_ratio: 0.1}}
