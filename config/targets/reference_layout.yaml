# Reference target layout of stewart-calib (units: mm; documented in vision/stereo/README.md).
# Clusters of §4 Step 3. Each target: its ID and nominal position in the cluster's own frame
# (from the drawing; `stewart` surveys the clusters and then uses the measured coordinates).
# Targets are listed counter-clockwise about the cluster's +z axis: that fixes the sign of z.
#   {bb} base, 53-56: on the base plate's top surface ({B} lies on it), circle r = 300 mm at
#        0/90/180/270 deg (clear of the joints, which sit in pairs at 0/120/240 +- 10 deg); origin = centre of the fitted circle, x toward 56.
#   {aa} platform, 15-18: on the platform's top surface ({A} lies on it), circle r = 180 mm
#        (issue [V2]: spread over a radius >= 150 mm); origin = circle centre, x toward 18.
#   {ee} auxiliary tool, 36-39: a rigid 600 mm bar with a 240 mm cross piece, fixed beside the
#        platform; origin = target 37, x toward 39, z normal to the plane of 36-39.
name: reference
scheme: schneider        # ring code, DE19733466A1 bit order ([V1]); cctdecode | apriltag36h11
bits: 14                 # ring segments N
dot_diameter_mm: 10      # centre dot; code ring from 2r to 3r (outer diameter 30 mm)
clusters:
  bb:
    origin: circle
    x_toward: 56
    targets:
      - {id: 53, mm: [0, 300, 0]}
      - {id: 54, mm: [-300, 0, 0]}
      - {id: 55, mm: [0, -300, 0]}
      - {id: 56, mm: [300, 0, 0]}
  aa:
    origin: circle
    x_toward: 18
    targets:
      - {id: 15, mm: [0, 180, 0]}
      - {id: 16, mm: [-180, 0, 0]}
      - {id: 17, mm: [0, -180, 0]}
      - {id: 18, mm: [180, 0, 0]}
  ee:
    origin: 37
    x_toward: 39
    targets:
      - {id: 36, mm: [300, 120, 0]}
      - {id: 37, mm: [0, 0, 0]}
      - {id: 38, mm: [300, -120, 0]}
      - {id: 39, mm: [600, 0, 0]}
# Fixed transforms from the target frames to the kinematic frames (identity here: the clusters
# are centred on the plates, x along the kinematic x axes). B_T_A = B_T_bb * bb_T_aa * inv(A_T_aa).
transforms:
  B_T_bb: {t_mm: [0, 0, 0], angles_deg: [0, 0, 0]}
  A_T_aa: {t_mm: [0, 0, 0], angles_deg: [0, 0, 0]}
