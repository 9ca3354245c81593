"""The text summary of a simulation report (`gaitc simulate` without --json)."""

from __future__ import annotations

from typing import Any


def summary_text(r: dict[str, Any]) -> str:
    """A few lines saying what `simulate` found."""
    s = r["simulated"]
    lines = [f"simulated {s['kind']} {s['name']} on {s['robot']} ({'valid' if s['valid'] else 'INVALID'}), "
             f"{s['terrain']} terrain, {s['duration_s']:.3g} s at {s['control_rate_hz']:.0f} Hz, {s['engine']}",
             f"  forward speed    {r['forward_speed_m_s']:.3f} m/s (second half {r['steady_speed_m_s']:.3f} m/s"
             + (f"; tables say {r['table_ground_speed_m_s']:.3f} m/s)" if r.get("table_ground_speed_m_s") else ")"),
             f"  roll             mean {r['roll_mean_deg']:.2f}°, max {r['roll_max_deg']:.2f}°",
             f"  pitch            mean {r['pitch_mean_deg']:.2f}°, max {r['pitch_max_deg']:.2f}°",
             f"  min body height  {r['min_body_height_m']:.3f} m above the ground",
             f"  body on ground   {100 * r['body_ground_contact_fraction']:.1f} % of the time; airborne "
             f"{100 * r['airborne_fraction']:.1f} % (longest {r['longest_airborne_s'] * 1000:.0f} ms)",
             f"  hip tracking     max error {r['max_hip_tracking_error_rad']:.3f} rad"
             + (f" (all joints {r['max_joint_tracking_error_rad']:.3f} rad)"
                if r["max_joint_tracking_error_rad"] != r["max_hip_tracking_error_rad"] else ""),
             "  foot slip        " + (f"{r['foot_slip_m_s']:.3f} m/s mean, feet in stance"
                                     if r["foot_slip_m_s"] is not None else "no foot in stance"),
             f"  fell             {'yes' if r['fell'] else 'no'}"]
    if "stairs" in r:
        st = r["stairs"]
        lines.append(f"  stairs           climbed {st['steps_climbed']} of {st['count']} steps "
                     f"({st['rise_m']:g} m rise, {st['tread_m']:g} m tread, first at {st['start_m']:g} m)")
    if "transition" in r:
        t = r["transition"]
        if t["ended_at_s"] is None:  # --duration ended the run first
            lines.append(f"  transition       {t['from']} -> {t['to']}: requested at {t['requested_at_s']:.3f} s, "
                         + (f"started {t['started_at_s']:.3f} s, " if t["started_at_s"] is not None else "")
                         + "not finished when the run ended")
        else:
            lines.append(f"  transition       {t['from']} -> {t['to']}: started {t['started_at_s']:.3f} s, ended "
                         f"{t['ended_at_s']:.3f} s; {t['to']} then ran at {t['target_period_s']:.4g} s")
        d = t["during"]
        if d:
            lines.append(f"  during it        roll max {d['roll_max_deg']:.2f}°, pitch max {d['pitch_max_deg']:.2f}°, "
                         f"min height {d['min_body_height_m']:.3f} m")
    if "steering" in r:
        st = r["steering"]
        rate = st["rate"]
        lines.append(f"  steering         {st['parameter']} in {st['parameter_min']}..{st['parameter_max']}, at most "
                     f"{rate['max_per_s']:g}/s in steps of {rate['grid_step']}; {st['members_built']} members built, "
                     + ("all in the valid set" if st["always_in_valid_set"] else "NOT all in the valid set"))
        for g in st["segments"]:
            heading = (f"heading {g['heading_rate_deg_s']:+.1f}°/s once settled" if g["heading_rate_deg_s"] is not None
                       else "not settled")
            whole = g["segment_heading_rate_deg_s"]
            lines.append(f"    {g['from_s']:5.2f}–{g['to_s']:5.2f} s  {st['parameter']} -> {g['played']}"
                         + (f" (asked {g['command']})" if g["played"] != g["command"] else "")
                         + (f", reached at {g['reached_at_s']:.2f} s" if g["reached_at_s"] is not None
                            else ", not reached")
                         + f": {heading}" + (f" ({whole:+.1f}°/s over the segment)" if whole is not None else ""))
    if "render" in r:
        rr = r["render"]
        lines.append(f"  render           {'wrote ' + rr['path'] if rr['ok'] else 'failed: ' + rr['error']}")
    if "video" in r:
        v = r["video"]
        done = f"wrote {v['path']} ({v['frames']} frames at {v['fps']:g} fps)" if v["ok"] else f"failed: {v['error']}"
        lines.append(f"  video            {done}")
    return "\n".join(lines)
