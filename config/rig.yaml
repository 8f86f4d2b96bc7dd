# stewart-calibd configuration (documented in daemon/README.md). Units: mm, ms, µs, px as the keys say.
# Relative paths are relative to this file.

# Platform geometry (kinematics/geometry_yaml.hpp): IK of the leg readings, home pose.
platform: platforms/reference.yaml
# Stereo calibration and target layout of the vision measurement ([V2]), read by the coded_targets stage.
stereo_calibration: cameras/reference_stereo.yaml
target_layout: targets/reference_layout.yaml

# LCM: receive buffer large enough for a whole stereo message (see daemon/README.md, "Rig setup").
lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
# Optional: leg readings on their own URL (another port), so that image fragments overrunning the socket
# buffer cannot take leg readings with them (daemon/README.md, "Rig setup"). The controller publishes there.
# lcm_url_legs: "udpm://239.255.76.67:7668?ttl=0"

channels:
  stereo: STEWART_STEREO            # in:  bot_core.images_t with LEFT + RIGHT   (input.mode: images_t)
  left: STEWART_CAM_LEFT            # in:  bot_core.image_t                       (input.mode: image_pair)
  right: STEWART_CAM_RIGHT          # in:  bot_core.image_t                       (input.mode: image_pair)
  legs: STEWART_LEGS                # in:  stewart.leg_readings_t
  pose: STEWART_MEASURED_POSE       # out: stewart.measured_pose_t, one per stereo pair
  detections: STEWART_DETECTIONS    # stewart.stereo_detections_t: out of --role detect (and publish_detections: true),
                                    #   in with input.mode: detections
  detect_status: STEWART_DETECT_STATUS  # out: stewart.daemon_status_t of --role detect at 1 Hz
  status: STEWART_DAEMON_STATUS     # out: stewart.daemon_status_t at 1 Hz
  pose_request: STEWART_POSE_REQUEST        # out: stewart.pose_request_t, the next pose of the schedule
  schedule_status: STEWART_SCHEDULE_STATUS  # out: stewart.schedule_status_t, on every transition and at 1 Hz
  params: STEWART_KINEMATIC_PARAMS          # out: stewart.kinematic_params_t, latched (again on every status tick)
  command: STEWART_COMMAND                  # in:  stewart.command_t (start, abort, reset, identify now, skip pose)

input:
  mode: images_t                    # images_t | image_pair | detections (the calibration daemon measures the pairs
                                    # of a `stewart-calibd --role detect` on the camera host: daemon/README.md, "Roles")
  # images: images_t                # with mode: detections, how the cameras send (images_t | image_pair)
  pair_tolerance_us: 2000           # image_pair: largest utime difference of a pair
  width_px: 2048                    # of both cameras; every image is checked against it
  height_px: 1536
  max_bytes_per_pixel: 1            # largest raw pixel the cameras send (GRAY 1, BGR/RGB 3): receive-buffer check

queues:
  stereo_capacity: 4                # pairs waiting for the vision; the oldest is dropped when full
  workers: 1                        # vision worker threads (one measurement stage each)
  leg_capacity: 32768               # leg readings kept (65 s at 500 Hz, the simulated controller's rate)
  lcm_capacity: 4                   # messages LCM itself may hold per image subscription
  calibration_capacity: 1024        # measured pairs waiting for the calibration thread (oldest overwritten, counted)

timeouts:
  camera_silent_ms: 1000            # no stereo pair for longer: status says the cameras are silent
  legs_silent_ms: 500               # no leg reading for longer: the legs are silent
  leg_hold_ms: 50                   # newest leg reading may be this much older than a pair (else LEGS_UNAVAILABLE)

status_period_ms: 1000
publish_detections: false           # true: a daemon reading images also publishes stewart.stereo_detections_t

realtime:                           # SCHED_FIFO priorities (0 = normal scheduling; needs CAP_SYS_NICE or root)
  receive_priority: 0               # the LCM receive thread: a 6.3 MB pair must be read before the next fills the socket buffer
  worker_priority: 0                # the vision workers

measurement:
  stage: coded_targets              # [V1] ring targets + [V2] stereo chain (needs the two files above)
  coded_targets:
    polarity: light                 # light (retro-reflective) | dark (printed) | auto
    bb_T_ee_frames: 20              # without a bb_T_ee file: averaged from the first frames seeing {bb} and {ee}
                                    # (no pose before; more frames, a longer survey: less noise — scripts/demo: 200)
    bb_T_ee_covariance_frames: 20   # its covariance is that of at most this many frames: the detector's bias at the
                                    # survey's one view does not average (bench_bb_t_ee; 0: the plain mean's)
    reference_window: 1             # > 1 averages the static {ee} over that many frames (beyond the paper)
    threshold_offset: 20            # detector: a candidate pixel is this many grey levels above its local mean (0: auto)
    min_dot_diameter_px: 14         # detector: smallest centre dot (major axis); >= 14 lets the candidate search run on
                                    # a half-size image: 4.4x faster on the simulated rig with the same poses (daemon/README)
    parallel_cameras: true          # the left and right images of a pair are detected on two threads
    tracking:                       # [V3] follow the targets with ViSP's vpDot2 between full detections
      redetect_every: 0             # 0: a full detection of every image; K: every K-th pair, and at once when a
                                    # target is lost (poses within the centre noise of full detection: daemon/README)
    # bb_T_ee: bb_T_ee.yaml         # from `stewart survey`
  min_targets: 4
  min_sigma_mm: 0.005               # floor of the per-coordinate σ of the pose covariance

# The calibration loop ([D2], daemon/README.md "Calibration"): without `schedule` the daemon only measures.
calibration:
  schedule: schedules/reference.yaml  # `stewart schedule generate`: 72 calibration poses (Fig. 2) + 30 held-out validation poses
  mode: active                      # active: the daemon requests each pose | passive: dwells of the controller are matched
  start: false                      # true (or --start): run the schedule at once; else on a START command
  session_root: sessions            # session directories (journal, results) go here, relative to the working directory
  leg_tolerance_mm: 1.0             # arrived: every reading within this of the expected one
  leg_steady_mm: 0.005              # settled: std. dev. of each leg over steady_ms at most this
  pose_steady_mm: 0.03              # settled: std. dev. of the measured position over steady_ms
  pose_steady_deg: 0.02             # settled: std. dev. of the measured angles over steady_ms
  steady_ms: 500
  capture_frames: 10                # K stereo frames averaged per pose (outliers rejected)
  move_timeout_s: 30                # a pose not reached / settled / measured within these is skipped with the reason
  settle_timeout_s: 10
  capture_timeout_s: 10
  request_repeat_s: 2               # no leg moved this long after a pose request: send it again (a message lost on
                                    # the network), at most 3 times; the move timeout counts from the first (0: never)
  measurement_timeout_s: 120        # after START no pose is requested until the measurement gives a valid pose (the
                                    # online bb_T_ee averaged, cameras streaming); none within this: FAULT (0: no hold)
  min_poses: 7                      # identification needs at least this many calibration poses (§2: 7 is the minimum)
  holdout_every: 0                  # without validation poses in the schedule: hold out every k-th pose (0: none)
  min_validation_fraction: 0.8      # never publish on fewer held-out poses than this share of the schedule's (rounded up)
  model: paper                      # error model: paper (the 42 parameters) | paper+scale (+ 6 actuator scale factors)
  robust: huber                     # huber | cauchy | none (the paper's plain least squares); outliers listed in report.json
  prior_mm: 0                       # sigma (mm) of a prior about nominal (the manufacturing tolerance); 0: none
  # min_validation_poses: 30        # or an exact number (overrides the fraction; 0: no minimum)
  max_iterations: 10                # identification (§3)
  weight_by_covariance: true        # weight each pose by its measured covariance
  dwell_ms: 1000                    # passive: legs steady this long make a dwell
  match_position_mm: 5              # passive: a dwell matches the nearest schedule pose within these
  match_orientation_deg: 0.5

# Safe bring-up ([P1], docs/bringup.md): every pose is checked before it is requested — against the workspace and
# this envelope around home (0: no limit); a pose that fails is skipped with the reason, never requested. Check a
# schedule first with `stewart-calibd --config rig.yaml --dry-run`. The speed limits go to the controller with each
# request (stewart.pose_request_t). Values for the reference platform and its schedules (±50/50/30 mm, ±10°).
safety:
  # home: {t_mm: [0, 0, 520], angles_deg: [0, 0, 0]}   # centre of the envelope (default: the platform's home)
  max_distance_mm: 80               # |t − t_home| of any requested pose
  max_rotation_deg: 20              # rotation angle from home's orientation
  max_step_mm: 160                  # one move: from where the platform is (forward kinematics of its readings)
  max_step_deg: 40
  max_speed_mm_s: 50                # the controller moves {A} no faster (translation) ...
  max_angular_speed_deg_s: 30       # ... and no faster (rotation)
  confirm_each: false               # true (or --confirm-each): wait for CONTINUE (stewart-command continue) before each move
  watchdog:                         # while driving: silence longer than these stops the requests and ABORTs (0: off)
    legs_silent_ms: 1000
    cameras_silent_ms: 2000

# stewart-sim ([E1], sim/README.md): the simulated rig's own settings. The daemon ignores this section.
sim:
  truth_channel: STEWART_SIM_TRUTH  # out: stewart.measured_pose_t with STATUS_TRUTH, the true pose at each exposure
  images_hz: 20                     # stereo pairs per second (--images-hz)
  legs_hz: 500                      # leg readings per second (--legs-hz)
  epoch_us: 1700000000000000        # --log mode: utime of simulated time 0 (2023-11-14T22:13:20Z)
  # Left camera in {B} (look-at, image up toward +z); the right camera follows from stereo_calibration's R, T.
  # 57.5 deg elevation, 1700 mm from (0, -50, 300) (sim/README.md, "Camera placement"): every platform target is
  # seen at most 64 deg off its normal over the +-10 deg workspace and at the Table 2 repeatability pose
  # (-14, 12, 1 deg), where the old 45 deg placement saw it at 74 deg and lost {aa}.
  camera_position_mm: [-400, -963.4, 1733.8]
  camera_look_at_mm: [0, -50, 300]
  # B_T_ee: the auxiliary tool, in front of the platform and below the platform targets' lines of sight; moved
  # with the cameras so that it stays in the image and in front of the plate and legs.
  tool_pose: {t_mm: [-300, -425, 425], angles_deg: [0, 0, 0]}
  plate_radius_mm: 250              # platform plate (occludes): radius, top surface = z 0 of {A}
  plate_thickness_mm: 25
  truth_mean_position_mm: 2.5       # --write-truth: mean position error before calibration (Table 4: 2.539)
  truth_mean_orientation_deg: [0.2, 0.35]  # --write-truth: draws are repeated until the mean orientation error is inside
  render:
    blur_sigma_px: 0.8              # defocus (Gaussian sigma, px)
    noise_sigma: 2.0                # sensor noise (grey levels)
    ink: 230                        # grey level of the (retro-reflective) targets
    supersample: 8                  # sub-samples per axis at target edges
    dot_supersample: 16             # at the centre dots' edges (what the centres are measured on)
    optical_oversample: 2           # targets blurred at 2x2 sub-pixels before pixel integration (0: blur their pixels)
    occlusion: true                 # draw plate and legs; they hide base targets
    clutter: true                   # boxes and bright screw heads in the background
    threads: 2                      # 2: left and right camera render in parallel (same images as 1)
  actuators: {v_max_mm_s: 50, a_max_mm_s2: 200}      # trapezoidal profile of each leg
  encoder: {resolution_mm: 0.001, noise_mm: 0.0005}  # quantisation and Gaussian noise of the readings
  effects:                          # outside the 42-parameter model; all off (0) by default
    base_target_sigma_mm: 0         # installation error of each base target (sigma per axis)
    platform_target_sigma_mm: 0     # installation error of each platform target
    bb_offset: {t_mm: [0, 0, 0], angles_deg: [0, 0, 0]}  # true B_T_bb = layout's B_T_bb * this
    aa_offset: {t_mm: [0, 0, 0], angles_deg: [0, 0, 0]}  # true A_T_aa = layout's A_T_aa * this
    # actuator scale error and backlash live in the truth file (--write-truth --actuator-scale-ppm P --backlash-mm B)
