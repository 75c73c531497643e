"""gearfault.diagnosis: telling periodic, fault and chaotic points and sections apart.

* :mod:`.estimators` — ``DBSCANDiagnoser``, ``HDBSCANDiagnoser`` (scikit-learn contract);
* :mod:`.rules` — section descriptors, tooth-locked averaging, the fault-vs-chaos rule;
* :mod:`.eps` — the k-distance knee and the Eps search;
* :mod:`.scaling` — phase-plane and robust normalisation;
* :mod:`.evaluate`, :mod:`.baselines` — splits, metrics, k-means / sideband / gradient boosting;
* :mod:`.realdata` — window features of recordings, leave-one-load-out;
* :mod:`.nested` — nested leave-one-load-out (configuration chosen on the training loads);
* :mod:`.modelfile` — model files (JSON + npz) with their card.

Nothing below this stage imports it; importing the package itself imports nothing heavy.
"""
