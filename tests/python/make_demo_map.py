"""ctest fixture python_demo_map: makes the demo map once for the Python tests.
usage: make_demo_map.py WORKDIR   (GNSSRAY_CLI names the gnssray command)"""
import sys

from conftest import make_demo_map

print(make_demo_map(sys.argv[1]))
