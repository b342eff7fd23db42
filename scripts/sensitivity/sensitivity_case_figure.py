"""Step: one case's poles against the reference case's, nondimensional (the form of the paper's
Figs. 15-18); one job per case, so that a change of one case redraws its figure only."""

from scripts.sensitivity.shifts import load_poles, plot_comparison


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    ref = load_poles(snakemake.input.reference)
    case = load_poles(snakemake.input.case)
    plot_comparison(snakemake.output[0], ref, case, snakemake.params.title)


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
