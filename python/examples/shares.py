"""Action shares over time, as an area chart (docs/python.md, "Action shares over time").

    python python/examples/shares.py shares.png

Trains on 4 minutes of the built-in store-front scene, fits a held-out minute and plots,
second by second, the share of people doing each action. Needs matplotlib
(``pip install "./python[plot]"``).
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

import crowdfit  # noqa: E402


def main(out: str) -> None:
    train = crowdfit.storefront(seconds=240, seed=1)
    graph = crowdfit.preprocess(train, "out/py-graph")
    held = crowdfit.storefront(seconds=60, seed=2)
    fitted = crowdfit.fit(graph, held, seed=1)

    people = fitted[fitted.kind == "person"]
    shares = pd.crosstab(people.frame // 25, people.action, normalize="index")
    ax = shares.drop(columns="none").plot.area(figsize=(9, 3), xlabel="second", ylabel="share")
    ax.legend(loc="upper left", bbox_to_anchor=(1, 1), fontsize=8)
    plt.tight_layout()
    plt.savefig(out, dpi=100)
    print(f"wrote {out}: {len(shares)} seconds, {len(shares.columns) - 1} actions")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "shares.png")
