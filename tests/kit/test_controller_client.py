#!/usr/bin/env python3
"""kit/python/stewart_calib over memq:// (one in-process LCM): the test plays the daemon.

  PYTHONPATH=build/lcmtypes/python:kit/python .venv/bin/python tests/kit/test_controller_client.py
"""
import math
import random
import unittest

import lcm
from stewart import kinematic_params_t, leg_readings_t, pose_request_t, schedule_status_t

from stewart_calib import ControllerClient, Geometry, rotation

# config/platforms/reference.yaml (B_i, A_i, S_i): q = 0 at home, t = (0, 0, 520) mm.
B = [[295.442326, -52.094453, 40.0], [295.442326, 52.094453, 40.0], [-102.606043, 281.907786, 40.0],
     [-192.836283, 229.813333, 40.0], [-192.836283, -229.813333, 40.0], [-102.606043, -281.907786, 40.0]]
A = [[128.557522, -153.208889, -35.0], [128.557522, 153.208889, -35.0], [68.404029, 187.938524, -35.0],
     [-196.961551, 34.729636, -35.0], [-196.961551, -34.729636, -35.0], [68.404029, -187.938524, -35.0]]
S = [485.900882] * 6


def params(B, A, S, k, cal_id="", identified=False):
    m = kinematic_params_t()
    m.calibration_id, m.platform = cal_id, "reference"
    m.source = kinematic_params_t.SOURCE_IDENTIFIED if identified else kinematic_params_t.SOURCE_NOMINAL
    m.base_joints_mm, m.platform_joints_mm, m.initial_offsets_mm, m.actuator_scale = B, A, S, k
    m.model = "paper+scale" if identified else ""
    return m


def request(t, angles, index, total):
    m = pose_request_t()
    m.calibration_id, m.index, m.total, m.t_mm, m.angles_rad, m.leg_tolerance_mm = "cal-test", index, total, t, angles, 1.0
    return m


class Rig:
    def __init__(self, **kw):
        self.lc = lcm.LCM("memq://")
        self.legs = []
        self.lc.subscribe("STEWART_LEGS", lambda ch, d: self.legs.append(leg_readings_t.decode(d)))
        self.client = ControllerClient(self.lc, **kw)

    def send(self, channel, m):
        self.lc.publish(channel, m.encode())
        while self.lc.handle_timeout(0) > 0:
            pass


class KitPython(unittest.TestCase):
    def test_rotation_is_eq17(self):
        a, b, g = 0.1, -0.2, 0.3
        R = rotation(a, b, g)
        # R = Rz(g) Ry(b) Rx(a): its first column is Rz(g) Ry(b) e_x.
        self.assertAlmostEqual(R[0][0], math.cos(g) * math.cos(b), places=15)
        self.assertAlmostEqual(R[2][0], -math.sin(b), places=15)
        self.assertAlmostEqual(R[2][2], math.cos(b) * math.cos(a), places=15)
        det = (R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0])
               + R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]))
        self.assertAlmostEqual(det, 1.0, places=14)

    def test_refuses_before_parameters_then_obeys_with_nominal_ik(self):
        seen = []
        r = Rig(q_min=-150, q_max=150, on_pose=lambda cmd: seen.append(cmd) or "")
        r.send("STEWART_POSE_REQUEST", request([0, 0, 520], [0, 0, 0], 0, 2))
        self.assertEqual(r.client.refused, 1)
        self.assertIn("no kinematic parameters received yet", r.client.message)
        r.send("STEWART_KINEMATIC_PARAMS", params(B, A, S, [0.0] * 6))
        r.send("STEWART_POSE_REQUEST", request([0, 0, 520], [0, 0, 0], 1, 2))
        self.assertEqual(len(seen), 1)
        self.assertLess(max(abs(q) for q in seen[0].q_target), 1e-5)  # home: q = 0 (6-digit file values)
        self.assertEqual(r.client.message, "")
        r.client.publish_legs(1700000000000000, seen[0].q_target, leg_readings_t.STATE_HOLDING)
        r.client.publish_legs(1700000000002000, seen[0].q_target, leg_readings_t.STATE_HOLDING)
        r.send("STEWART_POSE_REQUEST", request([0, 0, 520], [0, 0, 0], 1, 2))  # pumps the readings too
        self.assertEqual([m.seq for m in r.legs], [1, 2])
        self.assertEqual(r.legs[1].utime, 1700000000002000)

    def test_refusal_reason_goes_out_with_the_readings(self):
        r = Rig(q_min=-150, q_max=150, on_pose=lambda cmd: "")
        r.send("STEWART_KINEMATIC_PARAMS", params(B, A, S, [0.0] * 6))
        r.send("STEWART_POSE_REQUEST", request([0, 0, 920], [0, 0, 0], 4, 9))
        r.client.publish_legs(1, [0.0] * 6)
        r.send("STEWART_POSE_REQUEST", request([0, 0, 520], [0, 0, 0], 5, 9))
        r.client.publish_legs(2, [0.0] * 6)
        r.send("STEWART_POSE_REQUEST", request([0, 0, 520], [0, 0, 0], 5, 9))
        self.assertRegex(r.legs[0].controller_message, r"^pose request refused: pose 5/9: leg 1 stroke: q = 3\d\d\.\d+ mm > 150 mm$")
        self.assertEqual(r.legs[1].controller_message, "")
        self.assertEqual((r.client.refused, r.client.obeyed), (1, 2))
        r2 = Rig(on_pose=lambda cmd: "emergency stop pressed")
        r2.send("STEWART_KINEMATIC_PARAMS", params(B, A, S, [0.0] * 6))
        r2.send("STEWART_POSE_REQUEST", request([0, 0, 520], [0, 0, 0], 0, 1))
        self.assertEqual(r2.client.message, "pose request refused: pose 1/1: emergency stop pressed")

    def test_speed_limits_and_abort_once(self):
        seen, aborts = [], []
        r = Rig(on_pose=lambda cmd: seen.append(cmd) or "", on_abort=lambda cid, why: aborts.append((cid, why)))
        r.send("STEWART_KINEMATIC_PARAMS", params(B, A, S, [0.0] * 6))
        m = request([0, 0, 520], [0, 0, 0], 0, 2)
        m.max_speed_mm_s, m.max_angular_speed_rad_s = 20.0, 0.1
        r.send("STEWART_POSE_REQUEST", m)
        self.assertEqual((seen[0].max_speed_mm_s, seen[0].max_angular_speed_rad_s), (20.0, 0.1))
        st = schedule_status_t()
        st.calibration_id, st.state, st.message = "cal-other", schedule_status_t.STATE_ABORTED, "not ours"
        r.send("STEWART_SCHEDULE_STATUS", st)
        self.assertEqual(aborts, [])
        st.calibration_id, st.message = "cal-test", "watchdog: no leg readings for 1.05 s"
        for _ in range(3):
            r.send("STEWART_SCHEDULE_STATUS", st)
        self.assertEqual(aborts, [("cal-test", "watchdog: no leg readings for 1.05 s")])
        self.assertEqual(r.client.aborts, 1)

    def test_identified_parameters_applied_once_with_scale(self):
        rng = random.Random(7)
        Bi = [[v + rng.uniform(-1, 1) for v in p] for p in B]
        Ai = [[v + rng.uniform(-1, 1) for v in p] for p in A]
        Si = [s + rng.uniform(-1, 1) for s in S]
        ki = [rng.uniform(-1e-3, 1e-3) for _ in range(6)]
        applied = []
        r = Rig(on_params=applied.append)
        m = params(Bi, Ai, Si, ki, "cal-20261218T103000Z", identified=True)
        for k in range(3):  # latched: again every status period
            m.utime = 1000 + k
            r.send("STEWART_KINEMATIC_PARAMS", m)
        self.assertEqual(len(applied), 1)
        g = applied[0]
        self.assertTrue(g.identified)
        self.assertEqual((g.calibration_id, g.model), ("cal-20261218T103000Z", "paper+scale"))
        t, ang = [-20.0, 30.0, 510.0], [-0.05, 0.04, 0.1]
        R = rotation(*ang)
        for i, q in enumerate(g.ik(t, ang)):
            v = [t[r_] + sum(R[r_][c] * Ai[i][c] for c in range(3)) - Bi[i][r_] for r_ in range(3)]
            self.assertAlmostEqual(Si[i] + q * (1 + ki[i]), math.sqrt(sum(x * x for x in v)), places=9)
        nominal = Geometry(B, A, S, [0.0] * 6).ik(t, ang)
        self.assertGreater(max(abs(a - b) for a, b in zip(g.ik(t, ang), nominal)), 0.05)

    def test_malformed_parameters_are_not_applied(self):
        r = Rig()
        bad = list(S)
        bad[4] = -3.0
        r.send("STEWART_KINEMATIC_PARAMS", params(B, A, bad, [0.0] * 6, "cal-bad", identified=True))
        self.assertIsNone(r.client.geometry)
        self.assertIn("cal-bad", r.client.params_error)
        self.assertIn("initial offset", r.client.params_error)


if __name__ == "__main__":
    unittest.main(verbosity=2)
