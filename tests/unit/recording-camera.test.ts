// The camera in a recording (issue 14 §2): a still written by the page's recorder comes back out of the
// file, through @mcap/core's reader, as a foxglove.CompressedImage on /camera/image with the JPEG's bytes.
import { describe, expect, it } from 'vitest';
import { SessionRecorder } from '../../web/src/recording/writer';
import { mcapRecords } from '../../web/src/recording/reader';
import { CHANNELS, TOPIC, fromBase64, type StartRecord } from '../../web/src/recording/format';

const START: StartRecord = { format: 1, source: 'test', config: {}, maps: '', mid_session: false };

async function recorded(write: (r: SessionRecorder) => void): Promise<Uint8Array> {
  const r = await SessionRecorder.create(START, 0, 1.7e12);
  write(r);
  const parts = [await r.take(), await r.finish()];
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) out.set(p, (at += p.length) - p.length);
  return out;
}

describe('camera stills in a recording', () => {
  it('come back as foxglove.CompressedImage messages with the JPEG bytes and their time', async () => {
    // A JPEG's start-of-image and end-of-image markers around a few bytes: the recorder does not decode it.
    const jpeg = Uint8Array.of(0xff, 0xd8, 0xff, 0xe0, 1, 2, 3, 0xff, 0xd9);
    const file = await recorded((r) => {
      r.cameraImage(2500, jpeg);
      r.cameraImage(4500, new Uint8Array(0)); // nothing grabbed: nothing written
    });
    const records = await mcapRecords(file);
    const schema = records.find((x) => x.type === 'Schema' && x.name === 'foxglove.CompressedImage');
    const channel = records.find((x) => x.type === 'Channel' && x.topic === TOPIC.camera);
    expect(schema && channel && channel.type === 'Channel' && schema.type === 'Schema' && channel.schemaId === schema.id).toBe(true);
    const messages = records.filter((x) => x.type === 'Message' && channel?.type === 'Channel' && x.channelId === channel.id);
    expect(messages).toHaveLength(1);
    const m = messages[0];
    if (m.type !== 'Message') throw new Error('not a message');
    const v = JSON.parse(new TextDecoder().decode(m.data)) as { format: string; frame_id: string; data: string; timestamp: { sec: number; nsec: number } };
    expect(v.format).toBe('jpeg');
    expect(v.frame_id).toBe('camera');
    expect([...fromBase64(v.data)]).toEqual([...jpeg]);
    // 2.5 s after the clock's origin, which is 1.7e12 ms of the epoch.
    expect(v.timestamp.sec * 1000 + v.timestamp.nsec / 1e6).toBeCloseTo(1.7e12 + 2500, 3);
    expect(CHANNELS.some((c) => c.topic === TOPIC.camera && c.schema === 'foxglove.CompressedImage')).toBe(true);
  });
});
