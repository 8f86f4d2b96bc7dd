# Reference 6-6 Stewart platform of stewart-calib (units: mm; angles in degrees where the key says _deg).
#
# The paper's Table 1 values are not in its text, so this is a realistic platform of the same class
# (a laboratory hexapod with electric actuators), documented in config/platforms/README.md:
#   base joints     B_i on a circle of radius 300 mm, in pairs 20 deg apart centred at 0/120/240 deg,
#                   40 mm above the base plate ({B} lies on the base plate, z up);
#   platform joints A_i on a circle of radius r_a = 200 mm, in pairs 20 deg apart centred at 60/180/300 deg,
#                   35 mm below the platform's top surface ({A} lies on that surface);
#   home            520 mm above the base plate, level; S_i = leg length at home, so q = 0 at home.
#   actuators       +/-150 mm stroke; legs 50 mm in diameter; spherical joints with 35 deg cones, mounted
#                   along each leg's home direction (joint_axes below).
name: reference
base_joints_mm:
  - [295.442326, -52.094453, 40.000000]
  - [295.442326, 52.094453, 40.000000]
  - [-102.606043, 281.907786, 40.000000]
  - [-192.836283, 229.813333, 40.000000]
  - [-192.836283, -229.813333, 40.000000]
  - [-102.606043, -281.907786, 40.000000]
platform_joints_mm:
  - [128.557522, -153.208889, -35.000000]
  - [128.557522, 153.208889, -35.000000]
  - [68.404029, 187.938524, -35.000000]
  - [-196.961551, 34.729636, -35.000000]
  - [-196.961551, -34.729636, -35.000000]
  - [68.404029, -187.938524, -35.000000]
initial_offsets_mm: [485.900882, 485.900882, 485.900882, 485.900882, 485.900882, 485.900882]
home:
  t_mm: [0, 0, 520]
  angles_deg: [0, 0, 0]
limits:
  stroke_mm: [-150, 150]
  base_joint_cone_deg: 35
  platform_joint_cone_deg: 35
  leg_diameter_mm: 50
# The joints are mounted along the legs' home direction, so the cone angles count from there.
joint_axes:
  base:
    - [-0.343454, -0.208097, 0.915825]
    - [-0.343454, 0.208097, 0.915825]
    - [0.351944, -0.193392, 0.915825]
    - [-0.008490, -0.401489, 0.915825]
    - [-0.008490, 0.401489, 0.915825]
    - [0.351944, 0.193392, 0.915825]
  platform:
    - [0.343454, 0.208097, -0.915825]
    - [0.343454, -0.208097, -0.915825]
    - [-0.351944, 0.193392, -0.915825]
    - [0.008490, 0.401489, -0.915825]
    - [0.008490, -0.401489, -0.915825]
    - [-0.351944, -0.193392, -0.915825]
