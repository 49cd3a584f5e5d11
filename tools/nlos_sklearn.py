#!/usr/bin/env python3
"""scikit-learn on exactly the folds `rtls nlos eval --write-folds` used: the side-by-side check of
docs/nlos.md. Reads the labelled channel table (Bielefeld naming), the folds CSV (one `fold` per
row) and prints accuracy and macro-F1 per model, pooled over the folds as rtls does.

  rtls nlos eval --data T.csv --cv 5 --write-folds folds.csv
  /usr/bin/python3 tools/nlos_sklearn.py --data T.csv --folds folds.csv [--features all|script]
      [--models hgb,rf,nb,svm,mlp] [--classes 2|3]

Models (scikit-learn defaults unless named): hgb HistGradientBoostingClassifier, rf
RandomForestClassifier(n_estimators=50) as the dissertation, nb GaussianNB, svm SVC (RBF), mlp
MLPClassifier(3 x 128, max_iter=500). nb, svm and mlp see standardised features (fitted on the
training folds), as in the dissertation. svm and mlp take minutes on 29 k rows."""
import argparse
import csv
import sys
import time

import numpy as np
from sklearn.ensemble import HistGradientBoostingClassifier, RandomForestClassifier
from sklearn.metrics import accuracy_score, f1_score
from sklearn.naive_bayes import GaussianNB
from sklearn.neural_network import MLPClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

ALL = ["Dist", "FP", "FPAmp1", "FPAmp2", "FPAmp3", "CIR", "stdN", "maxN", "preamCnt", "RSS_CIR", "RSS_FP",
       "powerDiff"]
SCRIPT = ["Dist", "FPAmp1", "CIR"]


def models(seed):
    return {
        "hgb": lambda: HistGradientBoostingClassifier(random_state=seed),
        "rf": lambda: RandomForestClassifier(n_estimators=50, random_state=seed, n_jobs=1),
        "nb": lambda: make_pipeline(StandardScaler(), GaussianNB()),
        "svm": lambda: make_pipeline(StandardScaler(), SVC(kernel="rbf")),
        "mlp": lambda: make_pipeline(StandardScaler(),
                                     MLPClassifier(hidden_layer_sizes=(128, 128, 128), max_iter=500,
                                                   random_state=seed)),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--folds", required=True)
    ap.add_argument("--features", default="all")
    ap.add_argument("--models", default="hgb,rf,nb")
    ap.add_argument("--classes", type=int, default=3, choices=[2, 3])
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    names = ALL if a.features == "all" else SCRIPT if a.features == "script" else a.features.split(",")
    with open(a.data, newline="") as f:
        rows = list(csv.DictReader(f))
    x = np.array([[float(r[n]) for n in names] for r in rows])
    y = np.array([int(r["Label"]) for r in rows])
    if a.classes == 2:
        y = np.where(y == 1, 1, 2)
    with open(a.folds, newline="") as f:
        folds = np.array([int(r["fold"]) for r in csv.DictReader(f)])
    if len(folds) != len(y):
        sys.exit(f"{a.folds}: {len(folds)} folds for {len(y)} rows")
    table = models(a.seed)
    for name in a.models.split(","):
        predicted = np.zeros_like(y)
        start = time.time()
        for k in np.unique(folds):
            test = folds == k
            m = table[name]()
            m.fit(x[~test], y[~test])
            predicted[test] = m.predict(x[test])
        print(f"{name:4s} accuracy {accuracy_score(y, predicted):.4f}  macro-F1 "
              f"{f1_score(y, predicted, average='macro'):.4f}  ({time.time() - start:.1f} s, features "
              f"{','.join(names)})")


if __name__ == "__main__":
    main()
