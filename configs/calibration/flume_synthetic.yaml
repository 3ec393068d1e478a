# yaml-language-server: $schema=../schema/calibration.schema.json
# The flume of flume_table4.yaml with the AUH turned 45 deg to the waves and five motions measured at both
# wave heights, with phases: the design the synthetic study (bench/bench_calibration.py, the tests) uses to
# check that every effect in the library is named from data in which it is hidden.
base: flume_table4.yaml
name: flume_synthetic
description: >-
  Synthetic design: the reference study's flume, AUH turned 45 deg to the waves, surge, sway, heave, roll and
  pitch measured with phases at H = 0.1 and 0.2 m, T = 1 ... 5 s.
wave_heading_deg: 45
dofs: [surge, sway, heave, roll, pitch]
bem:
  coefficients: data/measured/flume_synthetic_bem.nc
