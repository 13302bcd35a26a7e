"""The metric of section 2 (eqs 2–7), closed-form tensor operations, and the tidal metric of
section 5.
"""
