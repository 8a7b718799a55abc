"""The model in Python: lights, interference functions, interventions, conditions and simulate."""
