# Used by catkin_python_setup(); do not run directly.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=[
    "mbcbf", "mbcbf.backups", "mbcbf.intention", "mbcbf.sim", "mbcbf.ground", "mbcbf.ros"], package_dir={"": "src"}))
