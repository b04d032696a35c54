// Serial Port panel: the last bytes in each direction as hex, byte rates, and Pause (freeze the view).
import { ByteRate, hexRows } from './hex';
import type { SerialTraffic } from '../../../runtime/messages';
import { hIn } from '../../dom';

const KEEP_BYTES = 512;

export class SerialPanel {
  readonly root: HTMLElement;
  paused = false;
  private rx: number[] = [];
  private tx: number[] = [];
  private readonly rxRate = new ByteRate();
  private readonly txRate = new ByteRate();
  private readonly rxView: HTMLElement;
  private readonly txView: HTMLElement;
  private readonly rates: HTMLElement;
  private totals = { rx: 0, tx: 0 };

  constructor(doc: Document) {
    this.root = hIn(doc, 'div');
    this.root.className = 'panel serial';
    const bar = hIn(doc, 'div');
    bar.className = 'panel-bar';
    const pause = hIn(doc, 'button');
    pause.type = 'button';
    pause.textContent = 'Pause';
    pause.addEventListener('click', () => {
      this.paused = !this.paused;
      pause.textContent = this.paused ? 'Resume' : 'Pause';
    });
    this.rates = hIn(doc, 'span');
    this.rates.className = 'serial-rates';
    bar.append(pause, this.rates);
    const cols = hIn(doc, 'div');
    cols.className = 'serial-cols';
    const col = (title: string): HTMLElement => {
      const c = hIn(doc, 'div');
      const h = hIn(doc, 'div');
      h.className = 'serial-title';
      h.textContent = title;
      const pre = hIn(doc, 'pre');
      pre.className = 'hex';
      c.append(h, pre);
      cols.append(c);
      return pre;
    };
    this.rxView = col('Robot → core (rx)');
    this.txView = col('Core → robot (tx)');
    this.rxView.dataset.dir = 'rx';
    this.txView.dataset.dir = 'tx';
    this.root.append(bar, cols);
  }

  add(t: SerialTraffic, nowMs: number): void {
    this.totals = { rx: t.rx_total, tx: t.tx_total };
    this.rxRate.add(nowMs, t.rx_total);
    this.txRate.add(nowMs, t.tx_total);
    if (this.paused) return;
    keep(this.rx, t.rx);
    keep(this.tx, t.tx);
  }

  /** The link's baud rate (the chosen robot model's: 57600 Create, 115200 Create 2), for the load share. */
  baud = 57600;

  render(visible: boolean): void {
    this.rates.textContent =
      ` rx ${this.rxRate.perSecond().toFixed(0)} B/s (${this.totals.rx} B total) · ` +
      `tx ${this.txRate.perSecond().toFixed(0)} B/s (${this.totals.tx} B total)` +
      ` · ${(((this.rxRate.perSecond() * 10) / this.baud) * 100).toFixed(1)} % of ${this.baud} baud in`;
    if (!visible || this.paused) return;
    this.rxView.textContent = hexRows(this.rx).join('\n');
    this.txView.textContent = hexRows(this.tx).join('\n');
  }
}

function keep(into: number[], bytes: Uint8Array): void {
  for (const b of bytes) into.push(b);
  if (into.length > KEEP_BYTES) into.splice(0, into.length - KEEP_BYTES);
}
