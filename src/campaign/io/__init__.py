"""Files: the run-file and WEFD-table schemas of ../shared/design.md, atomic writes, readers.

The only part of the package that touches files.
"""

from campaign.io.atomic import atomic_path, ensure_writable_folder, write_atomic
from campaign.io.runfile import build_run_dataset, read_run, write_netcdf
from campaign.io.wefdtable import build_wefd_dataset, read_wefd, write_wefd

__all__ = [
    "atomic_path",
    "ensure_writable_folder",
    "write_atomic",
    "build_run_dataset",
    "read_run",
    "write_netcdf",
    "build_wefd_dataset",
    "read_wefd",
    "write_wefd",
]
