"""A short study written in Python with the mgtcal module: simulate trials of the paper's
scenario, calibrate each with two pipelines (the paper's methods, and ml + kabsch + wahba),
compare each stage's answer with the truth, print the RMS errors and plot their distributions.

    PYTHONPATH=build/python /usr/bin/python3 examples/python_study.py --trials 50 --plot study.png

(with the module installed by `pip install .`, PYTHONPATH is not needed). Takes about a second.
"""
import argparse

import numpy as np

import mgtcal

PIPELINES = {
    "paper": dict(intrinsic="paper_ls", inter_sensor="paper_lm", ins="plane_normal"),
    "ml+kabsch+wahba": dict(intrinsic="ml", inter_sensor="kabsch", ins="wahba"),
}
ARCSEC_PER_RAD = 180 * 3600 / np.pi


def rotation_error_arcsec(R, R_true):
    return np.arccos(np.clip((np.trace(R @ R_true.T) - 1) / 2, -1, 1)) * ARCSEC_PER_RAD


def errors(result, truth):
    """Per-stage errors against the truth of the whole pipeline's answer: offsets (nT, every sensor
    and axis), the inter-sensor rotations of sensors 2..4 and the INS rotation (arcsec). Each stage
    inherits the errors of those before it (results/README.md scores stage 2 and 3 on the exact
    calibration of the stages before, so its figures are smaller)."""
    estimated, true = result["calibration"], truth["calibration"]
    offsets = [s["h"] - t["h"] for s, t in zip(estimated["sensors"], true["sensors"])]
    inter = [rotation_error_arcsec(s["R_inter"], t["R_inter"])
             for s, t in zip(estimated["sensors"][1:], true["sensors"][1:])]
    return {"offset error (nT)": np.ravel(offsets), "inter-sensor rotation error (arcsec)": np.array(inter),
            "INS rotation error (arcsec)": np.array([rotation_error_arcsec(estimated["R_ins"], true["R_ins"])])}


def study(trials):
    found = {name: {} for name in PIPELINES}
    for k in range(trials):
        dataset = mgtcal.simulate(trial=k)
        for name, choice in PIPELINES.items():
            result = mgtcal.calibrate(dataset, **choice)
            if not result["usable"]:
                print(f"trial {k}: {name} failed")
                continue
            for metric, values in errors(result, dataset.truth).items():
                found[name].setdefault(metric, []).append(values)
    return {name: {m: np.concatenate(v) for m, v in metrics.items()} for name, metrics in found.items()}


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    metrics = list(next(iter(results.values())))
    fig, axes = plt.subplots(1, len(metrics), figsize=(4 * len(metrics), 3.2))
    for ax, metric in zip(axes, metrics):
        for name, values in results.items():
            ax.hist(np.abs(values[metric]), bins=20, alpha=0.6, label=name)
        ax.set_xlabel("|" + metric + "|")
    axes[0].set_ylabel("count")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=50)
    parser.add_argument("--plot", help="write the error histograms to this PNG file")
    args = parser.parse_args()
    results = study(args.trials)
    print(f"RMS errors against the truth over {args.trials} trials of the paper's scenario")
    for metric in next(iter(results.values())):
        print(f"  {metric:38s}" + "".join(f"{name}: {np.sqrt(np.mean(v[metric] ** 2)):8.3f}   "
                                            for name, v in results.items()))
    if args.plot:
        plot(results, args.plot)
        print(f"histograms in {args.plot}")


if __name__ == "__main__":
    main()
