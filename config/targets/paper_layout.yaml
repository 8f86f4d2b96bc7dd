# The paper's target layout (§4 Step 3): four coded targets per cluster, equally spaced on a circle
# of radius 25 mm ({bb} 53-56, {aa} 15-18), and the auxiliary tool {ee} 36-39 of the same size.
# Same conventions as reference_layout.yaml (vision/stereo/README.md). Orientation measured with
# these small clusters is limited by the centre noise (see the README's accuracy table).
name: paper
scheme: schneider
bits: 14
dot_diameter_mm: 5       # outer ring diameter 15 mm, fits the 35 mm spacing
clusters:
  bb:
    origin: circle
    x_toward: 56
    targets:
      - {id: 53, mm: [0, 25, 0]}
      - {id: 54, mm: [-25, 0, 0]}
      - {id: 55, mm: [0, -25, 0]}
      - {id: 56, mm: [25, 0, 0]}
  aa:
    origin: circle
    x_toward: 18
    targets:
      - {id: 15, mm: [0, 25, 0]}
      - {id: 16, mm: [-25, 0, 0]}
      - {id: 17, mm: [0, -25, 0]}
      - {id: 18, mm: [25, 0, 0]}
  ee:
    origin: 37
    x_toward: 39
    targets:
      - {id: 36, mm: [25, 25, 0]}
      - {id: 37, mm: [0, 0, 0]}
      - {id: 38, mm: [25, -25, 0]}
      - {id: 39, mm: [50, 0, 0]}
transforms:
  B_T_bb: {t_mm: [0, 0, 0], angles_deg: [0, 0, 0]}
  A_T_aa: {t_mm: [0, 0, 0], angles_deg: [0, 0, 0]}
