// The Spline Lab's settings form. It parses what the user typed into numbers; whether a number is
// acceptable is the core's decision (its error names the value and the allowed range), so the
// HTML min/max only guide the spinner buttons.
import { SPLINE_KERNELS, type SplineKernel, type SplineLabSettings } from '../../core/spline-lab';
import { h } from '../../ui/dom';

export const DEFAULT_SETTINGS: SplineLabSettings = {
  kernel: 'natural',
  // The report's Spline Navigation defaults: 100 ms ticks; 129 mm = half the Create's 258 mm wheel base.
  target_speed_mm_s: 200,
  interval_ms: 100,
  wheel_offset_mm: 129,
  chord_length: false,
};

const KERNEL_LABELS: Record<SplineKernel, [label: string, title: string]> = {
  natural: ['Natural cubic', 'The report’s spline: C² continuous, zero curvature at both ends; may swing past the way points'],
  clamped: ['Clamped cubic', 'C² continuous with the end slopes given: how a path starts along the robot’s current heading'],
  'catmull-rom': ['Catmull-Rom', 'Centripetal Catmull-Rom: C¹, never overshoots between way points'],
};

type NumberKey = 'target_speed_mm_s' | 'interval_ms' | 'wheel_offset_mm';

interface NumberSpec {
  key: NumberKey;
  label: string;
  unit: string;
  min: number;
  max: number;
  step: number;
  title: string;
}

const NUMBER_FIELDS: NumberSpec[] = [
  { key: 'target_speed_mm_s', label: 'Target speed', unit: 'mm/s', min: 10, max: 500, step: 10, title: 'Speed along the navigation curve; the Create allows at most 500 mm/s per wheel' },
  { key: 'interval_ms', label: 'Interval', unit: 'ms', min: 10, max: 1000, step: 10, title: 'Time between two wheel-speed commands (one tick)' },
  { key: 'wheel_offset_mm', label: 'Wheel offset', unit: 'mm', min: 10, max: 300, step: 1, title: 'Distance from the robot centre to each wheel (half the wheel base)' },
];

export interface Controls {
  readonly element: HTMLElement;
  settings(): SplineLabSettings;
}

export function buildControls(onChange: (s: SplineLabSettings) => void): Controls {
  const current: SplineLabSettings = { ...DEFAULT_SETTINGS };
  const form = h('form');
  form.className = 'lab-controls';
  form.addEventListener('submit', (e) => e.preventDefault());

  const kernelRow = row('Kernel', 'kernel');
  const select = h('select');
  select.id = 'kernel';
  select.name = 'kernel';
  for (const k of SPLINE_KERNELS) {
    const o = new Option(KERNEL_LABELS[k][0], k, k === current.kernel, k === current.kernel);
    o.title = KERNEL_LABELS[k][1];
    select.append(o);
  }
  select.title = KERNEL_LABELS[current.kernel][1];
  select.addEventListener('change', () => {
    current.kernel = select.value as SplineKernel;
    select.title = KERNEL_LABELS[current.kernel][1];
    onChange({ ...current });
  });
  kernelRow.append(select);

  const chordRow = h('label');
  chordRow.className = 'check-row';
  const chord = h('input');
  chord.type = 'checkbox';
  chord.id = 'chord-length';
  chord.name = 'chord_length';
  chord.checked = current.chord_length;
  chord.addEventListener('change', () => {
    current.chord_length = chord.checked;
    onChange({ ...current });
  });
  chordRow.append(chord, ' Chord-length parameters');
  chordRow.title = 'Space the spline parameters by the distance between way points instead of 0, 1, 2, …';

  form.append(group('Spline', kernelRow, chordRow));

  const numberRows = NUMBER_FIELDS.map((spec) => {
    const r = row(spec.label, spec.key);
    r.title = spec.title;
    const wrap = h('span');
    wrap.className = 'with-unit';
    const input = h('input');
    input.type = 'number';
    input.id = spec.key;
    input.name = spec.key;
    input.min = String(spec.min);
    input.max = String(spec.max);
    input.step = String(spec.step);
    input.value = String(current[spec.key]);
    input.inputMode = 'decimal';
    const unit = h('span');
    unit.className = 'unit';
    unit.textContent = spec.unit;
    wrap.append(input, unit);
    r.append(wrap);
    input.addEventListener('input', () => {
      const v = input.valueAsNumber;
      input.classList.toggle('invalid', !Number.isFinite(v));
      if (!Number.isFinite(v)) return;
      current[spec.key] = v;
      onChange({ ...current });
    });
    return r;
  });
  form.append(group('Wheels', ...numberRows));

  return { element: form, settings: () => ({ ...current }) };
}

function row(label: string, forId: string): HTMLElement {
  const r = h('div');
  r.className = 'field-row';
  const l = h('label');
  l.htmlFor = forId;
  l.textContent = label;
  r.append(l);
  return r;
}

function group(legend: string, ...children: HTMLElement[]): HTMLFieldSetElement {
  const fs = h('fieldset');
  const lg = h('legend');
  lg.textContent = legend;
  fs.append(lg, ...children);
  return fs;
}
