# yaml-language-server: $schema=../schema/calibration.schema.json
# The synthetic design (flume_synthetic.yaml) with Table 1's disc hull and its free-flooding water
# (flume_table4_disc.yaml): the model against which a free-flooding volume hidden in a BEM solve of the changed
# body is to be named (the hidden-effect study without the inverse crime, bench/bench_calibration.py, the tests).
base: flume_synthetic.yaml
name: flume_synthetic_disc
auh:
  profile: disc
bem:
  coefficients: data/measured/flume_synthetic_disc_bem.nc
