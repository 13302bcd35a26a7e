"""The explorer's Qt-free view model: geometry and level of detail of the layers, labels, picking.
"""
