"""numba kernel of the driver (`renderer.py`): averaging each pixel's samples."""

from numba import njit

__all__ = ["pixel_means_kernel"]


@njit(cache=True, nogil=True, _nrt=False)
def pixel_means_kernel(a, b, per_sample, spp, row0, out):  # pragma: no cover
    """out[row0 + p] = the mean of rows p * spp .. p * spp + spp - 1 of per_sample, for
    pixels p in a..b: summed in sample order, then divided by spp, the very operations
    of numpy's ``reshape(-1, spp, k).mean(axis=1)`` (bit-identical to it), without its
    slow reduction over a short strided axis."""
    for p in range(a, b):
        s = p * spp
        for c in range(per_sample.shape[1]):
            acc = per_sample[s, c]
            for k in range(1, spp):
                acc += per_sample[s + k, c]
            out[row0 + p, c] = acc / spp
