"""Files: the run-file and WEFD-table schemas of docs/data.md, atomic writes, readers.

The only part of the package that touches files: run files, WEFD tables, checkpoints, particle
snapshots (netCDF and VTK) and run status files.
"""

from campaign.io.atomic import atomic_path, ensure_writable_folder, write_atomic
from campaign.io.checkpoint import Checkpoint, checkpoint_path, load_checkpoint_for, read_checkpoint, write_checkpoint
from campaign.io.runfile import build_run_dataset, read_run, run_file_header, write_netcdf
from campaign.io.snapshots import (
    build_snapshot_dataset,
    read_snapshots,
    select_snapshot,
    snapshot_path,
    write_pvd,
    write_snapshots,
    write_vtu,
)
from campaign.io.status import read_status, status_path, write_status
from campaign.io.wefdtable import build_wefd_dataset, read_wefd, write_wefd

__all__ = [
    "atomic_path",
    "ensure_writable_folder",
    "write_atomic",
    "Checkpoint",
    "checkpoint_path",
    "load_checkpoint_for",
    "read_checkpoint",
    "write_checkpoint",
    "build_run_dataset",
    "read_run",
    "run_file_header",
    "write_netcdf",
    "build_snapshot_dataset",
    "read_snapshots",
    "select_snapshot",
    "snapshot_path",
    "write_pvd",
    "write_snapshots",
    "write_vtu",
    "read_status",
    "status_path",
    "write_status",
    "build_wefd_dataset",
    "read_wefd",
    "write_wefd",
]
