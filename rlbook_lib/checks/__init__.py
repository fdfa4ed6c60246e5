"""Exercise checks, one module per chapter; each runs the worked example and hidden cases.

See :mod:`rlbook_lib.exercises` for the mechanism.
"""
