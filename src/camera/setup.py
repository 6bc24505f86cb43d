# Installs the ROS-free library under src/camera for catkin (never run this directly).
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["camera"], package_dir={"": "src"}))
