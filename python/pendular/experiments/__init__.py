"""Experiment drivers, one module per experiment (``pendular.experiments.<name>``, each
defining ``EXPERIMENT``, a ``runner.Experiment`` subclass), run by ``pendular run``
through ``pendular.experiments.runner``. The config schemas are in ``pendular.config``.
"""
