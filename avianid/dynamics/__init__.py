"""Dynamics laws: inverse dynamics (support reactions), contact, actuation and wing aerodynamics."""
