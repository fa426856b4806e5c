"""The docking's headline in words an assembly engineer reads first (issue 23): will each pin
go in, are the key characteristics in tolerance, how far the result is from the best these
parts allow, and what the cell believes of each with its predicted 95 %. The terminal
summary, report.md and the recording open with these lines."""

from __future__ import annotations


def _mm(v: float | None) -> str:
    """A distance at the µm it means."""
    return "—" if v is None else f"{v:.3f} mm"


def _proven(b: dict, joints: int, req: dict) -> str:
    """What the cell's readings prove (ISO 14253-1: each figure inside its limit by its 95 %
    uncertainty), and when no reading could: the coaxiality's uncertainty alone above the limit."""
    if "joints_proven_in" not in b:
        return ""
    out = f"; its readings prove {b['joints_proven_in']} of {joints} in (ISO 14253-1: inside the limits by their 95 %)"
    limit = req.get("coaxiality_mm")
    if limit is not None and b["least_coaxiality_95_mm"] > limit:
        out += (f", and no reading of its instruments can: its 95 % of the radial offset, "
                f"{_mm(b['least_coaxiality_95_mm'])} at the best joint, exceeds the {_mm(limit)} allowed"
                + ("" if "probe_coaxiality_proven_in" in b else
                   "; what would: a probe through the ear bores (`twin capability --choose joint_probe`)"))
    if "probe_coaxiality_proven_in" in b:
        out += (f"; its bore probe proves the coaxiality of {b['probe_coaxiality_proven_in']} of {joints} in "
                f"(its 95 %: {_mm(b['probe_coaxiality_95_mm'])})")
    return out


def _asked(r: dict) -> tuple[str, str]:
    """The engineer's question and its answer's noun, by what the joint's requirement is."""
    if (r.get("requirement") or {}).get("kind") == "ream":
        return "Will the line-reaming clean every hole up?", "joints' holes would clean up"
    return "Will the pins go in?", "pins would go in"


def verdict(r: dict) -> str:
    """The run's first line: what the procedure did and what the sign-off says of it, one short
    sentence each (issue 40: "status: docked" below the tables while the headline said no pin
    would go in). Accepted means every pin in and every KC in tolerance, in the truth; what the
    cell's own readings prove follows."""
    done = r["status"].capitalize() + (f" ({r['reason']})" if r.get("reason") and r["status"] != "docked" else "")
    so = r.get("sign_off")
    if not so:
        return f"{done}. No sign-off: the run never reached its local stage."
    kc = so["kc"]
    accepted = so["joints_in"] == so["joints"] and kc["in_tolerance"]
    proven = so["believed"].get("joints_proven_in")
    return (f"{done}. Sign-off: {'accepted' if accepted else 'rejected'}, {so['joints_in']} of {so['joints']} "
            f"{_asked(r)[1]}, worst KC {_mm(kc['worst_mm'])} {'≤' if kc['in_tolerance'] else '>'} {_mm(kc['tolerance_mm'])}"
            + ("" if proven is None else f"; the cell's readings prove {proven} of {so['joints']} in") + ".")


def lines(r: dict) -> list[str]:
    """The headline sentences of a docking report (`report.json`'s dict); none if the run
    never reached its local stage."""
    so = r.get("sign_off")
    if not so:
        return []
    w, b, kc = so["worst_joint"], so["believed"], so["kc"]
    req = r.get("requirement", {})
    out = [f"{_asked(r)[0]} {so['joints_in']} of {so['joints']} joints meet their requirement"
           + (f" ({req['text']})" if req.get("text") else "") + ". "
           + f"Worst: fork {w['fork']}, radial offset {_mm(w['worst_coaxiality_mm'])}, "
           + (f"{_mm(-w['margins']['coaxiality_mm'])} over." if w["margins"]["coaxiality_mm"] < 0
              else f"{_mm(w['margins']['coaxiality_mm'])} to spare.")
           + f" The cell believes {b['joints_in']} of {so['joints']} in (worst {_mm(b['worst_coaxiality_mm'])}, "
           + f"at most {_mm(b['worst_coaxiality_bound_95_mm'])} at 95 %)" + _proven(b, so["joints"], req) + "."]
    line = (f"Key characteristics: the worst, {kc['worst']}, is {_mm(kc['worst_mm'])} from its design position "
            f"against a tolerance of {_mm(kc['tolerance_mm'])}: {'in' if kc['in_tolerance'] else 'out'}.")
    if "kc_worst_mm" in b:
        # the cell's own KC comes from the pose its loop drove to the target: near zero by
        # construction, so what it can vouch for is the bound, and the estimate is named as such
        own = f"its own estimate, {_mm(b['kc_worst_mm'])}, is the pose its loop drove to the target"
        line += (f" What the cell can vouch for: at most {_mm(b['kc_worst_bound_95_mm'])} at 95 % ({own})."
                 if "kc_worst_bound_95_mm" in b else f" The cell cannot check it: {own}.")
    out.append(line)
    f = so.get("floor")
    if f:
        best = ("no pose of these parts meets every joint's requirement" if f["no_pose_meets_every_requirement"]
                else f"the pose that places the KCs best with every joint in leaves {_mm(f['best_kcs_kc_worst_mm'])}")
        if f["excess_kc_mm"] >= 0.0:
            share = (f"The docking's own share of the worst KC: {_mm(f['excess_kc_mm'])}; the rest is the parts' "
                     f"tolerances.")
        elif so["joints_in"] < so["joints"]:   # below the floor by leaving joints out, which the floor does not
            ref = "that fit" if f["no_pose_meets_every_requirement"] else "that pose"
            share = (f"The worst KC is {_mm(-f['excess_kc_mm'])} closer than {ref} leaves it: the docking placed "
                     f"the KCs at the joints' expense ({so['joints'] - so['joints_in']} of {so['joints']} out).")
        else:   # every joint in and below the best-KC pose: that fit stopped short of its optimum
            share = (f"The docking's own share of the worst KC: none (it lies {_mm(-f['excess_kc_mm'])} closer than "
                     f"that pose, with every joint in).")
        out.append(f"Against the best these parts allow: a perfect hole-on-hole fit leaves the worst KC at "
                   f"{_mm(f['hole_on_hole_kc_worst_mm'])}; {best}. {share}")
    st = r["stages"][-1] if r.get("stages") else None
    if st and st.get("estimated"):
        out.append(f"The loop's residual (its own re-measurement after the last move, which the loop drives to zero; "
                   f"not the docking's accuracy): ΔP {_mm(st['estimated']['position_error_mm'])}, against the true "
                   f"{_mm(st['true']['position_error_mm'])} (the paper's eq. 22 figures are in its comparison table).")
    return out
