"""sitecustomize.py — lets Debian's ParaView 5.11 load Python plugins under Python 3.11.

ParaView's paraview/detail/pythonalgorithm.py does `from inspect import getargspec`, which Python
3.11 removed, so every Python plugin fails to load ("Failed to import
paraview.detail.pythonalgorithm"). Put this directory first on PYTHONPATH (viz/paraview does) and
the interpreter runs this file at start-up: it restores the name (the decorators only use `.args`,
which getfullargspec also has), then runs Debian's own sitecustomize if there is one.
"""
import inspect
import os

if not hasattr(inspect, "getargspec"):
    inspect.getargspec = inspect.getfullargspec

_debian = "/etc/python3.11/sitecustomize.py"
if os.path.exists(_debian):
    with open(_debian) as _f:
        exec(compile(_f.read(), _debian, "exec"))
