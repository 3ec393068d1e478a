# yaml-language-server: $schema=../schema/calibration.schema.json
# The reference study's flume roll test (flume_table4.yaml) with Table 1's outer shape: a disc 1.0 m x 0.44 m with a
# fully rounded rim, a fairing around the pressure hull; the water inside it (0.167 m3, what makes the 122.6 kg
# vehicle neutral) moves with it, and the wave loads act on the outer shape (docs/calibration.md). Run:
#   auh calibrate --case configs/calibration/flume_table4_disc.yaml --data data/measured/table4_roll.csv \
#     --out results/calibration/table4_disc
base: flume_table4.yaml
name: flume_table4_disc
auh:
  profile: disc          # rim_radius_m: half the height (fully rounded); free_flooding_volume_m3: for neutrality
bem:
  coefficients: data/measured/flume_table4_disc_bem.nc
