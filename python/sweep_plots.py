"""The summary plots of a sweep (python/sweep.py): final depth and mean power (over the window of
the statistics) against flow speed, one line per combination of the other swept values, the seeds'
spread around it."""

import matplotlib

matplotlib.use("Agg")  # headless: CI and servers have no display

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Swept columns that are not a line of their own: the x axis, and the seeds each line spreads over.
NOT_GROUPS = {"flow_speed", "seed"}
# The statuses of the cases that ran to the end (a warning's run went on) and so have results.
RAN = {"ok", "warning"}


def groups(rows, swept):
    """The rows of cases that ran by their values of the swept columns other than flow speed and
    seed."""
    keys = [c for c in swept if c not in NOT_GROUPS]
    result = {}
    for row in rows:
        if row["status"] in RAN:
            label = ", ".join(f"{k} {row[k]:g}" for k in keys)
            result.setdefault(label, []).append(row)
    return result


def by_speed(rows, column, factor):
    """(speeds, mean, lowest, highest) of column over the seeds at each flow speed."""
    speeds = sorted({row["flow_speed"] for row in rows})
    values = [np.array([row[column] * factor for row in rows if row["flow_speed"] == s]) for s in speeds]
    return (
        np.array(speeds),
        np.array([v.mean() for v in values]),
        np.array([v.min() for v in values]),
        np.array([v.max() for v in values]),
    )


def plot(rows, swept, out):
    """DIR/final_depth.png and DIR/power_curve.png; bars span the lowest to the highest seed."""
    window = sorted({row["stats_from"] for row in rows if row["status"] in RAN})
    since = f"from t = {window[0]:g} s to the end" if len(window) == 1 else "over the window of each case"
    panels = [
        ("final_depth", 1.0, "final depth [m]", "Final depth over fills and flow speeds", "final_depth.png"),
        ("mean_power", 1e-3, "mean power [kW]", f"Power curve: mean power {since}", "power_curve.png"),
    ]
    for column, factor, label, title, name in panels:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for group, members in groups(rows, swept).items():
            speeds, mean, low, high = by_speed(members, column, factor)
            ax.errorbar(speeds, mean, yerr=[mean - low, high - mean], marker="o", capsize=3, label=group or None)
        if column == "final_depth":
            ax.invert_yaxis()
            title += " (axis points down)"
        ax.set_xlabel("flow speed [m/s]")
        ax.set_ylabel(label)
        ax.set_title(f"{title}; bars: seed spread", fontsize=9)
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
