"""The controller side of stewart-calib in Python (kit/README.md), the same three duties as kit/controller_client.hpp:

  1. publish the actuator readings q_i at the controller's rate        stewart.leg_readings_t    (STEWART_LEGS)
  2. obey, or refuse with a reason, the daemon's pose requests         stewart.pose_request_t    (STEWART_POSE_REQUEST)
  3. take the latched kinematic parameters and move with them          stewart.kinematic_params_t (STEWART_KINEMATIC_PARAMS):
     leg targets by IK with the identified geometry (Eq. 1, q_i = (L_i - S_i) / (1 + k_i)).

A refusal goes out the way the daemon and lcm-spy read it: controller_message of every following leg reading says
why, until a request is obeyed. Python has no binding of the kinematics library: the IK below is Eq. 1 itself, and
the checks are the actuator stroke (q_min, q_max) and finiteness (the C++ client adds joint cones and leg
interference from the platform file). Needs only the standard library, `lcm` and the generated types.
"""
import math

from stewart import kinematic_params_t, leg_readings_t, pose_request_t, schedule_status_t

LEGS = 6


def rotation(alpha, beta, gamma):
    """R = Rz(gamma) Ry(beta) Rx(alpha) (Eq. 17), rows of a 3x3 matrix."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    cg, sg = math.cos(gamma), math.sin(gamma)
    return ((cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa),
            (sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa),
            (-sb, cb * sa, cb * ca))


class Geometry:
    """B_i (in {B}), A_i (in {A}), S_i and k_i of a stewart.kinematic_params_t."""

    def __init__(self, B, A, S, k, calibration_id="", identified=False, model=""):
        self.B, self.A, self.S, self.k = B, A, S, k
        self.calibration_id, self.identified, self.model = calibration_id, identified, model

    @classmethod
    def from_message(cls, m):
        g = cls([list(r) for r in m.base_joints_mm], [list(r) for r in m.platform_joints_mm],
                list(m.initial_offsets_mm), list(m.actuator_scale), m.calibration_id,
                m.source == kinematic_params_t.SOURCE_IDENTIFIED, m.model)
        values = [v for r in g.B + g.A for v in r] + g.S + g.k
        if not all(math.isfinite(v) for v in values):
            raise ValueError("a parameter is not finite")
        if any(s <= 0 for s in g.S):
            raise ValueError("an initial offset S_i is not > 0")
        if any(abs(k) >= 0.5 for k in g.k):
            raise ValueError("an actuator scale k_i is outside (-0.5, 0.5)")
        return g

    def leg_lengths(self, t, angles):
        """Eq. 1: L_i = |t + R A_i - B_i| (mm)."""
        R = rotation(*angles)
        out = []
        for a, b in zip(self.A, self.B):
            v = [t[r] + sum(R[r][c] * a[c] for c in range(3)) - b[r] for r in range(3)]
            out.append(math.sqrt(sum(x * x for x in v)))
        return out

    def ik(self, t, angles):
        """Actuator readings of a pose: q_i = (L_i - S_i) / (1 + k_i) (mm)."""
        return [(L - s) / (1.0 + k) for L, s, k in zip(self.leg_lengths(t, angles), self.S, self.k)]


class PoseCommand:
    """A pose request with its leg targets from the controller's current geometry."""

    def __init__(self, m, q_target):
        self.calibration_id, self.index, self.total, self.validation = m.calibration_id, m.index, m.total, m.validation
        self.t_mm, self.angles_rad = list(m.t_mm), list(m.angles_rad)
        self.q_expected_mm, self.leg_tolerance_mm = list(m.q_expected_mm), m.leg_tolerance_mm
        # The safety envelope's limits for this move (0: no limit): move no faster (docs/bringup.md).
        self.max_speed_mm_s, self.max_angular_speed_rad_s = m.max_speed_mm_s, m.max_angular_speed_rad_s
        self.q_target = q_target


class ControllerClient:
    """on_pose(cmd) -> "" to obey (drive the actuators to cmd.q_target) or the reason for refusing;
    on_params(geometry) after a new set of parameters was applied; on_abort(calibration_id, why) once when the
    daemon aborts the session whose requests came here (the watchdog, an operator's ABORT). Before any parameters arrive (the daemon
    publishes its nominal ones at start and again every status period) every request is refused."""

    def __init__(self, lc, q_min=None, q_max=None, legs="STEWART_LEGS", pose_request="STEWART_POSE_REQUEST",
                 params="STEWART_KINEMATIC_PARAMS", on_pose=None, on_params=None,
                 schedule_status="STEWART_SCHEDULE_STATUS", on_abort=None):
        self.lc, self.q_min, self.q_max, self.legs_channel = lc, q_min, q_max, legs
        self.on_pose, self.on_params, self.on_abort = on_pose, on_params, on_abort
        self.aborts, self._driving_for = 0, ""
        self.geometry, self.message, self.params_error = None, "", ""
        self.seq = self.obeyed = self.refused = self.params_applied = 0
        self._last = None
        lc.subscribe(pose_request, self._on_request)
        lc.subscribe(params, self._on_params)
        lc.subscribe(schedule_status, self._on_status)

    def publish_legs(self, utime, q, state=leg_readings_t.STATE_UNKNOWN):
        """1. One reading of the six actuators (mm) at utime (us since the epoch)."""
        m = leg_readings_t()
        self.seq += 1
        m.utime, m.seq, m.q_mm, m.controller_state, m.controller_message = utime, self.seq, list(q), state, self.message
        self.lc.publish(self.legs_channel, m.encode())

    def check(self, t, angles):
        """2. (q targets, "") when the pose can be driven to with the current geometry, else (None, reason)."""
        if self.geometry is None:
            return None, "no kinematic parameters received yet"
        if not all(math.isfinite(v) for v in list(t) + list(angles)):
            return None, "pose is not finite"
        q = self.geometry.ik(t, angles)
        for i, v in enumerate(q):
            if self.q_min is not None and v < self.q_min:
                return None, f"leg {i + 1} stroke: q = {v:.3f} mm < {self.q_min:g} mm"
            if self.q_max is not None and v > self.q_max:
                return None, f"leg {i + 1} stroke: q = {v:.3f} mm > {self.q_max:g} mm"
        return q, ""

    def handle(self, timeout_ms):
        return self.lc.handle_timeout(timeout_ms)

    def _on_request(self, channel, data):
        m = pose_request_t.decode(data)
        self._driving_for = m.calibration_id
        q, why = self.check(m.t_mm, m.angles_rad)
        if not why and self.on_pose:
            why = self.on_pose(PoseCommand(m, q)) or ""
        if why:
            self.refused += 1
            self.message = f"pose request refused: pose {m.index + 1}/{m.total}: {why}"
        else:
            self.obeyed += 1
            self.message = ""

    def _on_status(self, channel, data):
        m = schedule_status_t.decode(data)
        if m.state != schedule_status_t.STATE_ABORTED or m.calibration_id != self._driving_for:
            return  # once per session: ABORTED comes again every status period
        self._driving_for = ""
        self.aborts += 1
        if self.on_abort:
            self.on_abort(m.calibration_id, m.message)

    def _on_params(self, channel, data):
        if data == self._last:  # latched: the same message again every status period (utime aside)
            return
        m = kinematic_params_t.decode(data)
        try:
            g = Geometry.from_message(m)
        except ValueError as e:
            self.params_error = f"kinematic parameters '{m.calibration_id}' not applied: {e}"
            return
        if self.geometry is not None and (g.B, g.A, g.S, g.k, g.calibration_id) == (
                self.geometry.B, self.geometry.A, self.geometry.S, self.geometry.k, self.geometry.calibration_id):
            self._last = data
            return
        self.geometry, self._last, self.params_error = g, data, ""
        self.params_applied += 1
        if self.on_params:
            self.on_params(g)
