"""The MuJoCo world: scene assembly, stepping, contacts, sensors and actuation.

With `recording`, the only part of the package that imports MuJoCo. Importing this package
itself imports nothing heavy; import its modules.
"""
