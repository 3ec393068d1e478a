# yaml-language-server: $schema=../schema/calibration.schema.json
# The reference study's flume roll test (flume_table4.yaml) with the flume's side walls in the BEM: the AUH between
# the walls x = ±0.9 m by images (hydro/bem/channel.py; docs/calibration.md). Run:
#   auh calibrate --case configs/calibration/flume_table4_walls.yaml --data data/measured/table4_roll.csv \
#     --out results/calibration/table4_walls
base: flume_table4.yaml
name: flume_table4_walls
flume:
  walls_in_bem: true
  images_exact: 2        # images per side with Capytaine's full Green function (5.4 m and more away: the rest)
  images_point: 8        # then point sources of the propagating mode to the 8th, the far form beyond
bem:
  coefficients: data/measured/flume_table4_walls_bem.nc
