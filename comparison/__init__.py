"""comparison: command-line interface and reports comparing the reduced theories with the FEM.

Kept import-light on purpose: the CLI's fast commands must not pull in sympy,
matplotlib or scikit-fem, so nothing is imported here.
"""
