# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""PNG plots of a gap diagnosis (matplotlib, Agg backend: no display needed)."""

from pathlib import Path
from typing import Any, Dict, List, Mapping

import numpy as np

__all__ = ['write_plots']


def _pyplot() -> Any:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _map_panel(ax: Any, m: Mapping[str, Any], title: str, vmax: float) -> Any:
    rms = np.array([[np.nan if v is None else v for v in row] for row in m['rms']], dtype=float)
    ex, ey = m['x_edges_deg'], m['y_edges_deg']
    im = ax.imshow(rms, origin='lower', aspect='auto', extent=(ex[0], ex[-1], ey[0], ey[-1]),
                   vmin=0.0, vmax=vmax, cmap='viridis')
    ax.set_xlabel('alpha_x (deg)')
    ax.set_ylabel('alpha_y (deg)')
    ax.set_title(title)
    return im


def write_plots(report: Mapping[str, Any], folder: Path) -> List[str]:
    """Write the plots of ``report`` (with its private ``_fits``) into ``folder``.

    Files: ``gap_map.png`` (RMS residual over the FOV, baseline and with the selected
    effects), ``residual_vs_angle.png`` (per-sample residual against each angle, before and
    after), ``effects.png`` (held-out raw RMS per candidate). Returns the file names.
    """
    plt = _pyplot()
    folder = Path(folder)
    names: List[str] = []
    where = report.get('where')
    unit = report.get('raw_unit', '')
    if where:
        maps = [('baseline (nominal + nuisance)', where['fov_map'])]
        if 'fov_map_after' in where:
            sel = ' + '.join(report['selected']['effects'])
            maps.append((f'with {sel}', where['fov_map_after']))
        vals = [v for _, m in maps for row in m['rms'] for v in row if v is not None]
        vmax = max(vals) if vals else 1.0
        fig, axes = plt.subplots(1, len(maps), figsize=(5.5 * len(maps), 4.5), squeeze=False)
        im = None
        for ax, (title, m) in zip(axes[0], maps):
            im = _map_panel(ax, m, title, vmax)
        fig.colorbar(im, ax=axes[0].tolist(), label=f'RMS raw residual ({unit})')
        fig.savefig(folder / 'gap_map.png', dpi=90)
        plt.close(fig)
        names.append('gap_map.png')
    fits: Dict[str, Any] = report.get('_fits', {})
    model = fits.get('model')
    if model is not None:
        idx = np.arange(model.n_samples)
        ang = model.angles_deg
        curves = [('baseline', fits['baseline'])]
        if fits.get('selected') is not None:
            curves.append(('selected', fits['selected']))
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for label, fit in curves:
            pw, _, _, _ = model.gap_power(fit.params, fit.nuisance, idx)
            y = np.sqrt(np.clip(pw, 0.0, None))
            for j, ax in enumerate(axes):
                ax.plot(ang[:, j], y, '.', ms=2, alpha=0.5, label=label)
        for j, ax in enumerate(axes):
            ax.set_xlabel(f"alpha_{'xy'[j]} (deg)")
            ax.set_ylabel(f'per-sample RMS residual ({unit})')
            ax.legend(loc='upper right')
        fig.suptitle('residual against angle')
        fig.tight_layout()
        fig.savefig(folder / 'residual_vs_angle.png', dpi=90)
        plt.close(fig)
        names.append('residual_vs_angle.png')
    effects = report.get('effects', [])
    if effects:
        fig, ax = plt.subplots(figsize=(8, 0.4 * len(effects) + 1.5))
        labels = [e['name'] for e in effects][::-1]
        after = [e['heldout']['raw_rms_after'] for e in effects][::-1]
        before = effects[0]['heldout']['raw_rms_before']
        ax.barh(labels, after, color=['C2' if e['significant'] else 'C7'
                                      for e in effects][::-1])
        ax.axvline(before, color='C3', ls='--', label='baseline')
        ax.set_xlabel(f'held-out raw RMS with the effect ({unit})')
        ax.legend(loc='lower right')
        fig.tight_layout()
        fig.savefig(folder / 'effects.png', dpi=90)
        plt.close(fig)
        names.append('effects.png')
    return names
