"""RCOF monitor results -> shoe_floor_msgs messages (RcofState, GaitEvent, StepSummary, SlipAlert).

Builders take a namespace of message classes (``types.RcofState``, ``.GaitEvent``, ``.StepSummary``,
``.SlipAlert``, ``.Header``, ``.Time``): rclpy classes in the node, rosbags typestore classes in the
offline stage (:func:`rosbags_rcof_types`). Times: header stamps [ns], as in the core.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

from shoe_floor_ros.core.rcof.gait_events import HEEL_STRIKE, GaitEvent
from shoe_floor_ros.core.rcof.monitor import RcofAlert, RcofSample
from shoe_floor_ros.core.rcof.steps import StepSummaryData
from shoe_floor_ros.msgconv.common import finite_or_zero, header_msg, time_msg

PHASE_SWING, PHASE_STANCE = 0, 1
TYPE_ONSET = 2      # SlipAlert.TYPE_ONSET: RCOF above ACOF = global slip predicted (SFI Sec. 4)
SOURCE_RCOF = 2     # SlipAlert.SOURCE_RCOF


def build_rcof_state(types: Any, stamp_ns: int, frame_id: str, s: RcofSample) -> Any:
    """RcofState stamped with the input sample's stamp; rcof is 0 (never NaN) when not valid."""
    return types.RcofState(header=header_msg(types, stamp_ns, frame_id), valid=bool(s.valid),
                           rcof=float(s.rcof) if s.valid else 0.0, normal_force_n=float(s.normal_force_n),
                           shear_force_n=float(s.shear_force_n), stance_percent=float(s.stance_percent),
                           gait_phase=PHASE_STANCE if s.in_stance else PHASE_SWING)


def build_gait_event(types: Any, frame_id: str, foot: str, ev: GaitEvent) -> Any:
    return types.GaitEvent(header=header_msg(types, ev.stamp_ns, frame_id), type=int(ev.kind),
                           foot=foot, normal_force_n=float(ev.normal_force_n), step_index=int(ev.step_index))


def build_step_summary(types: Any, frame_id: str, foot: str, st: StepSummaryData) -> Any:
    """StepSummary; header.stamp = the toe-off time."""
    return types.StepSummary(
        header=header_msg(types, st.toe_off_ns, frame_id), foot=foot, step_index=int(st.step_index),
        heel_strike=time_msg(types, st.heel_strike_ns), toe_off=time_msg(types, st.toe_off_ns),
        stance_duration_s=float(st.stance_duration_s),
        peak_rcof_weight_acceptance=float(st.peak_rcof_weight_acceptance),
        peak_rcof_weight_acceptance_time_s=float(st.peak_rcof_weight_acceptance_time_s),
        peak_rcof_stance=float(st.peak_rcof_stance),
        peak_rcof_stance_time_s=float(st.peak_rcof_stance_time_s),
        available_cof=float(st.available_cof), margin=float(st.margin),
        slip_probability=float(st.slip_probability), partial=bool(st.partial))


def build_rcof_alert(types: Any, publish_ns: int, trigger_ns: int, frame_id: str, foot: str,
                     a: RcofAlert) -> Any:
    """SlipAlert (TYPE_ONSET, SOURCE_RCOF); header.stamp = publish time, trigger_stamp = sample stamp."""
    return types.SlipAlert(
        header=header_msg(types, publish_ns, frame_id), trigger_stamp=time_msg(types, trigger_ns),
        decision_stamp=time_msg(types, trigger_ns), type=TYPE_ONSET,
        foot=foot, source=SOURCE_RCOF, evidence_mask=SOURCE_RCOF, rcof=finite_or_zero(a.rcof),
        rcof_valid=math.isfinite(a.rcof), available_cof=finite_or_zero(a.available_cof),
        slip_fraction=0.0, confidence=finite_or_zero(a.confidence),
        sequence=int(a.sequence))


def rclpy_rcof_types() -> Any:
    """The message classes the builders need, rclpy (live)."""
    from builtin_interfaces.msg import Time
    from shoe_floor_msgs.msg import GaitEvent as GaitEventMsg
    from shoe_floor_msgs.msg import RcofState, SlipAlert, StepSummary
    from std_msgs.msg import Header

    return SimpleNamespace(RcofState=RcofState, GaitEvent=GaitEventMsg, StepSummary=StepSummary,
                           SlipAlert=SlipAlert, Header=Header, Time=Time)


def rosbags_rcof_types() -> Any:
    """The message classes the builders need, from the rosbags typestore (offline)."""
    from shoe_floor_ros.bag.typestore import typestore

    ts = typestore().types
    return SimpleNamespace(
        RcofState=ts["shoe_floor_msgs/msg/RcofState"], GaitEvent=ts["shoe_floor_msgs/msg/GaitEvent"],
        StepSummary=ts["shoe_floor_msgs/msg/StepSummary"], SlipAlert=ts["shoe_floor_msgs/msg/SlipAlert"],
        Header=ts["std_msgs/msg/Header"], Time=ts["builtin_interfaces/msg/Time"])


EVENT_NAMES = {HEEL_STRIKE: "heel_strike", 2: "toe_off"}
