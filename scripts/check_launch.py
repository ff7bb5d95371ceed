"""Check every launch/*.launch like roslaunch-check (Debian ships the library, not the script).

roslaunch.rlutil.check_roslaunch parses each file, resolves its includes and args, and checks
that every node's package and executable exist.  Exit status 1 on any problem.
"""
import glob
import os
import sys

from roslaunch.rlutil import check_roslaunch

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
files = sorted(glob.glob(os.path.join(root, "launch", "*.launch")))
failed = False
for path in files:
    error = check_roslaunch(path)
    print(f"{os.path.basename(path)}: {'OK' if error is None else 'FAILED: ' + error}")
    failed = failed or error is not None
print(f"checked {len(files)} launch files")
sys.exit(1 if failed else 0)
