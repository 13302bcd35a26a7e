"""Background work for the GUI: latest-wins task channels and the meshing runner.
"""
