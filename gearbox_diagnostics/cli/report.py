"""``gearbox report BAG --out DIR``: PNG plots of the synchronous averages of a recorded run.

For each gear (and its first channel, or every channel with ``--all-channels``), from the
last average of the run:

* ``fig6_gear<N>_<channel>.png``: the averaged signal over one revolution of the gear's shaft
  and its RMS amplitude spectrum against shaft order (the seed paper's Figure 6);
* ``fig7_gear<N>_<channel>.png``: amplitude and phase demodulation of the gear's mesh
  fundamental over the revolution (Figure 7);

and ``indicators_gear<N>.png``: every indicator, the suspected tooth and its confidence over
time, one line per channel. ``summary.txt`` and ``summary.json`` hold the ``gearbox analyze``
table and document. Plots use matplotlib's Agg backend (no display needed).
"""

import json
import os

import numpy as np

from gearbox_diagnostics.dsp import signals
from gearbox_diagnostics.cli.analyze import (add_analysis_arguments, analyze_bag,
                                             format_table, make_analyzer)
from gearbox_diagnostics.dsp.indicators import INDICATORS
from gearbox_sim.errors import BagError

HELP = "PNG plots of a recorded bag: averaged signal and spectrum, AM/PM, indicators over time"


def add_arguments(parser):
    """Add the bag path, ``--out`` and the analysis options to the subcommand's parser."""
    parser.add_argument("bag", help="rosbag2 folder or .mcap file")
    parser.add_argument("--out", required=True, metavar="DIR", help="folder for the PNGs")
    parser.add_argument("--all-channels", action="store_true",
                        help="Figures 6 and 7 for every channel, not only each gear's first")
    parser.add_argument("--max-order", type=int, default=None, metavar="K",
                        help="highest shaft order in the spectra (default 4 mesh harmonics)")
    add_analysis_arguments(parser)


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _tooth_axis(ax, result):
    teeth, suspect = result.gear.teeth, result.suspected_tooth
    step = max(1, teeth // 12)
    ax.set_xlim(0, teeth)
    ax.set_xticks(np.arange(0, teeth + 1, step))
    ax.set_xlabel("shaft angle [tooth pitches from the tachometer pulse]")
    if suspect is not None:
        lo = (suspect - 1 + result.tooth_offset) % teeth
        ax.axvspan(lo, min(lo + 1, teeth), color="tab:red", alpha=0.12,
                   label=f"suspected tooth {suspect} (confidence {result.confidence:.2f})")
        if lo + 1 > teeth:
            ax.axvspan(0, lo + 1 - teeth, color="tab:red", alpha=0.12)


def plot_average(result, path, max_order=None):
    """Write the averaged signal and its RMS amplitude spectrum (paper's Figure 6).

    Parameters
    ----------
    result : GearResult
        The average to plot.
    path : str
        PNG file to write.
    max_order : int, optional
        Highest shaft order shown (default four mesh harmonics).
    """
    plt = _pyplot()
    z = result.gear.teeth
    x = result.tsa
    p = x.size
    angle = np.arange(p) * z / p
    orders, amp = signals.amplitude_spectrum(x, rms=True)
    top = min(max_order or 4 * z + z // 2, orders[-1])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 7))
    a1.plot(angle, x, lw=0.8)
    _tooth_axis(a1, result)
    a1.set_ylabel(f"{result.channel}")
    a1.set_title(f"gear {result.gear.gear} ({z} teeth, {result.gear.shaft} shaft): "
                 f"synchronous average of {result.revolutions} revolutions, "
                 f"t = {result.t_first:.2f}..{result.t_last:.2f} s")
    if result.suspected_tooth is not None:
        a1.legend(loc="upper right", fontsize=8)
    a2.vlines(orders[1:top + 1], 0, amp[1:top + 1], lw=1.0)
    for h in range(1, top // z + 1):
        a2.axvline(h * z, color="tab:orange", lw=0.5, ls=":")
    a2.set_xlim(0, top + 1)
    a2.set_xlabel("shaft order (mesh harmonics dotted)")
    a2.set_ylabel("RMS amplitude")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_demodulation(result, path):
    """Write the amplitude and phase demodulation of the mesh fundamental (Figure 7).

    Parameters
    ----------
    result : GearResult
        The average to plot (its ``detail.demodulation``).
    path : str
        PNG file to write.

    Returns
    -------
    bool
        False if the demodulation was undefined (nothing written).
    """
    d = result.detail.demodulation if result.detail is not None else None
    if d is None:
        return False
    plt = _pyplot()
    z = result.gear.teeth
    angle = d.angle / (2 * np.pi) * z
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    a1.plot(angle, d.amplitude, lw=0.9)
    a1.set_ylabel("amplitude")
    a1.set_title(f"gear {result.gear.gear}, {result.channel}: demodulation of mesh order "
                 f"{d.carrier} (band +-{d.half_band} orders)")
    a2.plot(angle, d.phase, lw=0.9, color="tab:green")
    a2.set_ylabel("phase [rad]")
    for ax in (a1, a2):
        _tooth_axis(ax, result)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def plot_trends(results, gear, path):
    """Write every indicator of one gear over time, a line per channel.

    Parameters
    ----------
    results : list of GearResult
        All results (only those of ``gear`` are used).
    gear : GearSpec
        The gear.
    path : str
        PNG file to write.
    """
    plt = _pyplot()
    mine = [r for r in results if r.gear.gear == gear.gear]
    channels = list(dict.fromkeys(r.channel for r in mine))
    names = list(INDICATORS) + ["suspected_tooth", "confidence"]
    fig, axes = plt.subplots(4, 4, figsize=(15, 11), sharex=True)
    for ax, name in zip(axes.flat, names):
        for c in channels:
            rs = [r for r in mine if r.channel == c]
            t = [r.t_last for r in rs]
            if name == "suspected_tooth":
                v = [np.nan if r.suspected_tooth is None else r.suspected_tooth for r in rs]
            elif name == "confidence":
                v = [r.confidence for r in rs]
            else:
                v = [np.nan if r.indicators[name] is None else r.indicators[name] for r in rs]
            ax.plot(t, v, marker="o", ms=3, lw=1, label=c)
        ax.set_title(name, fontsize=9)
    for ax in axes.flat[len(names):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"gear {gear.gear} ({gear.teeth} teeth, {gear.shaft} shaft): indicators "
                 f"over time")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def run(args):
    """Analyse the bag and write the plots; return the exit status."""
    out = os.path.abspath(args.out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise BagError(f"cannot create the output folder {out}: {exc}") from None
    analyzer = make_analyzer(args)
    results, stats = analyze_bag(args.bag, analyzer)
    written = []
    for gear in analyzer.gears:
        mine = [r for r in results if r.gear.gear == gear.gear]
        if not mine:
            continue
        channels = analyzer.channels[gear.gear]
        for c in (channels if args.all_channels else channels[:1]):
            last = [r for r in mine if r.channel == c]
            if not last:
                continue
            r = last[-1]
            p6 = os.path.join(out, f"fig6_gear{gear.gear}_{c}.png")
            plot_average(r, p6, args.max_order)
            written.append(p6)
            p7 = os.path.join(out, f"fig7_gear{gear.gear}_{c}.png")
            if plot_demodulation(r, p7):
                written.append(p7)
        pt = os.path.join(out, f"indicators_gear{gear.gear}.png")
        plot_trends(results, gear, pt)
        written.append(pt)
    table = format_table(results, analyzer.counters, stats)
    with open(os.path.join(out, "summary.txt"), "w") as f:
        f.write(table + "\n")
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump({"bag": str(args.bag), "results": [r.to_dict() for r in results],
                   "counters": analyzer.counters, "messages": stats}, f, indent=1,
                  allow_nan=False)
    written += [os.path.join(out, "summary.txt"), os.path.join(out, "summary.json")]
    print(table)
    print(f"\nwrote {len(written)} files to {out}")
    for w in written:
        print(f"  {os.path.basename(w)}")
    return 0
