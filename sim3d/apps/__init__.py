"""The applications built on the simulator: the command line, the live window and the
modeller, the run the window plays and its energy ledger, pictures, the bench and
``describe``. The physics is :mod:`sim3d.core`'s; nothing here changes a run's numbers.
"""
