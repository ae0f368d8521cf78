"""Run ``baxter-grasp batch`` on a Ray cluster: one task per shard, retried, merged, read as a dataset.

Example::

    import baxter_grasp_ray

    ds = baxter_grasp_ray.run_batch("target/release/baxter-grasp", "out/grasps", shards=8,
                                    meshes="meshes/", extra_args=["--candidates", "50"])
    print(ds.count(), "grasps")
"""

from .batch import (
    MANIFEST_NAME,
    PID_DIR,
    STATUSES,
    BatchError,
    ShardBadInput,
    ShardError,
    ShardFailed,
    merge_manifests,
    pid_file_name,
    run_batch,
    shard_stem,
)

#: This package's version.
__version__ = "0.1.0"

__all__ = [
    "MANIFEST_NAME",
    "PID_DIR",
    "STATUSES",
    "BatchError",
    "ShardBadInput",
    "ShardError",
    "ShardFailed",
    "merge_manifests",
    "pid_file_name",
    "run_batch",
    "shard_stem",
    "__version__",
]
