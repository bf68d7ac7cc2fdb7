"""The DMP dataset: 13 point clouds of learned DMP parameters, stored in one HDF5 file.

In memory: :class:`PointCloud` (one per task and sub-task; columns :data:`TABLE_COLUMNS`, DMP
variants :data:`VARIANTS`, lookup keys :data:`KEY_KINDS`). On disk: :func:`write_dataset`,
:func:`load_dataset`, :func:`verify_dataset`, :func:`dataset_info` (layout: ``docs/format.md``,
version :data:`SCHEMA_VERSION`).
"""

from dmpbank.dataset._build import BuildReport, build_dataset
from dmpbank.dataset._hdf5 import (
    Dataset,
    dataset_info,
    dataset_path,
    default_dataset_path,
    load_dataset,
    write_dataset,
)
from dmpbank.dataset._model import KEY_KINDS, TABLE_COLUMNS, VARIANTS, PointCloud, variant_family
from dmpbank.dataset._verify import (
    DMP_FIELDS,
    FORMAT_NAME,
    SCHEMA_VERSION,
    VerifyReport,
    verify_dataset,
)

__all__ = [
    "DMP_FIELDS",
    "FORMAT_NAME",
    "KEY_KINDS",
    "SCHEMA_VERSION",
    "TABLE_COLUMNS",
    "VARIANTS",
    "BuildReport",
    "Dataset",
    "PointCloud",
    "VerifyReport",
    "build_dataset",
    "dataset_info",
    "dataset_path",
    "default_dataset_path",
    "load_dataset",
    "variant_family",
    "verify_dataset",
    "write_dataset",
]
