# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""PNG plots of calibration residuals against angle (matplotlib, Agg backend, no display)."""

import os
from pathlib import Path
from typing import Optional, Union

import numpy as np

__all__ = ['residual_plot']


def residual_plot(path: Union[str, os.PathLike], angles_deg: np.ndarray,
                  err_x_deg: np.ndarray, err_y_deg: np.ndarray, valid: np.ndarray,
                  holdout: Optional[np.ndarray] = None, title: str = '') -> Path:
    """Write a 2x2 figure of decoded-minus-truth error per axis against both angles.

    Args:
        path: output PNG file (written atomically).
        angles_deg: (N, 2) truth angles (alpha_x, alpha_y) in deg.
        err_x_deg, err_y_deg: (N,) per-axis errors in deg (NaN where invalid).
        valid: (N,) bool, samples decoded as valid.
        holdout: (N,) bool, held-out samples (drawn in a second colour), or None.
        title: figure title.

    Returns:
        The written path.

    """
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot as plt

    from sun_sensor_ros.io.atomic import atomic_path

    hold = np.zeros(len(valid), dtype=bool) if holdout is None else np.asarray(holdout, bool)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharey='row')
    for row, (err, lab) in enumerate(((err_x_deg, 'x'), (err_y_deg, 'y'))):
        for col, axis_name in enumerate(('alpha_x', 'alpha_y')):
            ax = axes[row, col]
            for sel, colour, name in ((valid & ~hold, 'tab:blue', 'training'),
                                      (valid & hold, 'tab:orange', 'held out')):
                if sel.any():
                    ax.plot(angles_deg[sel, col], err[sel], '.', ms=2, color=colour,
                            label=f'{name} ({int(sel.sum())})')
            bad = ~valid
            if bad.any():
                ax.plot(angles_deg[bad, col], np.zeros(int(bad.sum())), 'x', ms=3,
                        color='tab:red', label=f'invalid ({int(bad.sum())})')
            ax.axhline(0.0, color='k', lw=0.5)
            ax.set_xlabel(f'{axis_name} truth (deg)')
            ax.set_ylabel(f'error {lab} (deg)')
            ax.grid(True, alpha=0.3)
            if row == 0 and col == 0:
                ax.legend(fontsize=7, loc='best')
    fig.suptitle(title)
    fig.tight_layout()
    with atomic_path(path, suffix='.png') as tmp:
        fig.savefig(tmp, format='png', dpi=90)
    plt.close(fig)
    return Path(path)
