# Two spheres of radius 10 with a gap of 5 (the paper's Appendix B pair) in r-z, as YAML:
# vesicle energy -options_file_yaml input/two_spheres.yaml
geometry: axisymmetric
domain: 40,66
cells: 80,132
shape0_type: sphere
shape0_center: 0,20.5
shape0_radius: 10
shape1_type: sphere
shape1_center: 0,45.5
shape1_radius: 10
