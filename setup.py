"""Package discovery that ``pyproject.toml`` cannot express: the import packages ``arl.*`` live in
the top-level folders below (the design card's layout), and every package found under them ships,
so a new subpackage can never be left out of the wheel. Metadata and package data: pyproject.toml."""

from setuptools import find_namespace_packages, setup

PACKAGE_DIRS = {"arl": "arl", "arl.envs": "envs", "arl.algos": "algos", "arl.configs": "configs"}

setup(
    package_dir=PACKAGE_DIRS,
    packages=[
        f"{name}.{sub}" if sub else name
        for name, folder in PACKAGE_DIRS.items()
        for sub in ["", *find_namespace_packages(folder, exclude=["__pycache__", "*.__pycache__"])]
    ],
)
