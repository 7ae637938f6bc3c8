# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Where the gap lies: maps of the residual over the FOV, signal level, time and columns.

Every map works on a per-sample *power* (the squared residual, or the loss) and the power
expected from noise alone; the *excess* ``power - expected`` summed over a bin is that
bin's part of the gap, and its *share* is that excess over the total excess. The named
regions are the fewest FOV bins that together hold at least half the excess.
"""

from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

__all__ = ['fov_map', 'localise', 'profile']


def _edges(v: np.ndarray, nbins: int) -> np.ndarray:
    lo, hi = float(np.min(v)), float(np.max(v))
    if hi - lo < 1e-9:
        return np.array([lo - 0.5, hi + 0.5])
    return np.linspace(lo, hi, nbins + 1)


def _side(lo: float, hi: float, span: float, axis: str) -> str:
    c = 0.5 * (lo + hi)
    if abs(c) < 0.2 * span:
        return ''
    return ('+' if c > 0 else '-') + axis


def fov_map(angles_deg: np.ndarray, power: np.ndarray, expected: np.ndarray,
            nbins: int = 6) -> Dict[str, Any]:
    """Bin the per-sample power over the two angles (alpha_x, alpha_y) in deg.

    Returns the bin edges, the per-bin RMS (``sqrt(mean power)``, NaN for empty bins), the
    per-bin sample count and excess share. A single-axis sweep gets one bin on the other
    axis.
    """
    a = np.asarray(angles_deg, dtype=np.float64)
    ex = _edges(a[:, 0], nbins)
    ey = _edges(a[:, 1], nbins)
    ix = np.clip(np.searchsorted(ex, a[:, 0], side='right') - 1, 0, len(ex) - 2)
    iy = np.clip(np.searchsorted(ey, a[:, 1], side='right') - 1, 0, len(ey) - 2)
    shape = (len(ey) - 1, len(ex) - 1)
    cnt = np.zeros(shape)
    pw = np.zeros(shape)
    exc = np.zeros(shape)
    np.add.at(cnt, (iy, ix), 1.0)
    np.add.at(pw, (iy, ix), power)
    np.add.at(exc, (iy, ix), power - expected)
    with np.errstate(invalid='ignore', divide='ignore'):
        rms = np.sqrt(pw / cnt)
    total = float(np.sum(np.clip(exc, 0.0, None)))
    share = np.clip(exc, 0.0, None) / total if total > 0 else np.zeros(shape)
    return {'x_edges_deg': ex.tolist(), 'y_edges_deg': ey.tolist(), 'count': cnt,
            'rms': rms, 'excess': exc, 'share': share}


def _named_regions(m: Mapping[str, Any], min_total_share: float = 0.5,
                   max_regions: int = 6) -> List[Dict[str, Any]]:
    share = np.asarray(m['share'])
    ex, ey = np.asarray(m['x_edges_deg']), np.asarray(m['y_edges_deg'])
    span = max(abs(ex[0]), abs(ex[-1]), abs(ey[0]), abs(ey[-1]), 1e-9)
    order = np.argsort(share.ravel())[::-1]
    out, cum = [], 0.0
    for flat in order:
        s = float(share.ravel()[flat])
        if s <= 0 or len(out) >= max_regions or cum >= min_total_share:
            break
        j, i = np.unravel_index(flat, share.shape)
        xlo, xhi, ylo, yhi = ex[i], ex[i + 1], ey[j], ey[j + 1]
        where = '/'.join(p for p in (_side(xlo, xhi, span, 'X'), _side(ylo, yhi, span, 'Y'))
                         if p) or 'centre'
        out.append({'alpha_x_deg': [float(xlo), float(xhi)],
                    'alpha_y_deg': [float(ylo), float(yhi)],
                    'where': where, 'share': s,
                    'rms': float(np.asarray(m['rms'])[j, i]),
                    'count': int(np.asarray(m['count'])[j, i])})
        cum += s
    return out


def profile(values: np.ndarray, power: np.ndarray, expected: np.ndarray,
            nbins: int = 5) -> Dict[str, Any]:
    """Bin the power over one variable at its quantiles (equal counts per bin).

    Returns the bin edges, RMS and excess share per bin, and ``concentrated`` (the largest
    share exceeds twice the uniform share 1/nbins).
    """
    v = np.asarray(values, dtype=np.float64)
    ok = np.isfinite(v)
    v, pw, e = v[ok], np.asarray(power)[ok], np.asarray(expected)[ok]
    if v.size < nbins or np.ptp(v) <= 0:
        return {'edges': [], 'rms': [], 'share': [], 'concentrated': False}
    edges = np.unique(np.quantile(v, np.linspace(0, 1, nbins + 1)))
    k = np.clip(np.searchsorted(edges, v, side='right') - 1, 0, len(edges) - 2)
    nb = len(edges) - 1
    cnt = np.bincount(k, minlength=nb).astype(float)
    ps = np.bincount(k, weights=pw, minlength=nb)
    exc = np.clip(np.bincount(k, weights=pw - e, minlength=nb), 0.0, None)
    total = float(exc.sum())
    share = exc / total if total > 0 else np.zeros(nb)
    with np.errstate(invalid='ignore', divide='ignore'):
        rms = np.sqrt(ps / cnt)
    return {'edges': edges.tolist(), 'rms': rms.tolist(), 'share': share.tolist(),
            'concentrated': bool(share.max() > 2.0 / nb) if nb > 1 else False}


def localise(angles_deg: np.ndarray, power: np.ndarray, expected: np.ndarray,
             t: np.ndarray, signal: np.ndarray, extra: Mapping[str, np.ndarray],
             per_channel_power: Optional[np.ndarray] = None,
             channel_names: Sequence[str] = (), per_channel_expected: Optional[float] = None,
             nbins: int = 6) -> Dict[str, Any]:
    """Localise the gap over the FOV, signal level, time, extra columns and channels.

    ``power``/``expected``: (N,) per-sample residual power and its noise expectation.
    ``per_channel_power``: (N, C) per-channel power (channels, pixels) with
    ``per_channel_expected`` its noise expectation. Returns a JSON-friendly dict with the
    FOV map, the named regions, the profiles and the channel shares.
    """
    m = fov_map(angles_deg, power, expected, nbins)
    out: Dict[str, Any] = {
        'fov_map': {'x_edges_deg': m['x_edges_deg'], 'y_edges_deg': m['y_edges_deg'],
                    'rms': _nan_list(m['rms']), 'share': np.asarray(m['share']).tolist(),
                    'count': np.asarray(m['count']).astype(int).tolist()},
        'regions': _named_regions(m),
        'signal_level': profile(signal, power, expected),
        'time': profile(t, power, expected),
        'columns': {},
    }
    for name, col in extra.items():
        col = np.asarray(col)
        if col.dtype.kind in 'fiu' and np.isfinite(col.astype(float)).sum() >= 10:
            out['columns'][name] = profile(col.astype(float), power, expected)
    if per_channel_power is not None:
        pc = np.asarray(per_channel_power, dtype=np.float64)
        e = 0.0 if per_channel_expected is None else float(per_channel_expected)
        exc = np.clip(np.nansum(pc - e, axis=0), 0.0, None)
        tot = float(exc.sum())
        names = list(channel_names) or [str(i) for i in range(pc.shape[1])]
        shares = (exc / tot) if tot > 0 else np.zeros_like(exc)
        rms = np.sqrt(np.nanmean(pc, axis=0))
        order = np.argsort(shares)[::-1]
        out['channels'] = [{'name': names[i], 'share': float(shares[i]), 'rms': float(rms[i])}
                           for i in order[:16]]
    return out


def _nan_list(a: np.ndarray) -> list:
    return [[None if not np.isfinite(v) else float(v) for v in row] for row in np.asarray(a)]
