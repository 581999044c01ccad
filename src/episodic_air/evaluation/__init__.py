"""Evaluation: AIR against its peers on the same seeds, starts, noise, perturbations and demonstrations.

:mod:`~episodic_air.evaluation.spec` says what an evaluation runs, :mod:`~episodic_air.evaluation.evaluate`
runs it, one trial at a time (:mod:`~episodic_air.evaluation.trial`). Importing the package loads
nothing else, so that the command line reads the spec at once.
"""
