"""Rendering on Dask (`dask.distributed`): an animation's frames, or a still's tiles, as
tasks on a cluster, with the single-process render's pixels bit for bit.

`tasks` is what runs on a worker, `cluster` how the client reaches workers (TLS),
`assembly` what the client makes of the results, `progress` how it waits for them.
"""
