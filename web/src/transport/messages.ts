import { TransportError, type TransportErrorKind } from './transport';

// One sentence per failure, written for the person at the laptop: what happened and what to do.
export const MESSAGES: Record<TransportErrorKind, string> = {
  'no-webserial':
    'This browser has no WebSerial, so it cannot talk to a Create. Open emss in Chromium, Google Chrome or ' +
    'Microsoft Edge (version 89 or later), or use the Emulator.',
  'no-port': 'No serial port was chosen. Click Connect and pick the Create’s USB serial adapter.',
  'permission-denied':
    'The serial port could not be opened: permission denied. On Linux add yourself to the dialout group ' +
    '(sudo usermod -aG dialout $USER, then log out and in), and make sure no other program holds the port.',
  // Chromium on Linux reports a port held by another program and a port without permission alike
  // ("NetworkError: Failed to open serial port."), so this message names both causes.
  'port-busy':
    'The serial port could not be opened: another program (or another tab) has it open, or you lack ' +
    'permission to use it. Close the other program and click Connect again; on Linux add yourself to the ' +
    'dialout group (sudo usermod -aG dialout $USER, then log out and in).',
  'no-answer':
    'The robot did not answer within a second. Check that the Create is switched on (power LED lit), that the ' +
    'serial cable is plugged in at both ends, and that the battery is charged.',
  disconnected: 'The robot was disconnected (cable pulled or robot switched off). The stop was attempted; ' +
    'reconnect the cable and click Connect.',
  failed: 'The connection failed.',
};

/**
 * Turn whatever `requestPort`/`open` threw into one of our kinds. Chromium reports a user who closed the
 * chooser as NotFoundError, a port held by another process (or EACCES on Linux) as NetworkError/
 * InvalidStateError with "Failed to open serial port", and a blocked permission as SecurityError.
 */
export function classifySerialError(err: unknown, during: 'request' | 'open' | 'read' | 'write'): TransportError {
  if (err instanceof TransportError) return err;
  const name = (err as { name?: string } | null)?.name ?? '';
  const text = String((err as { message?: string } | null)?.message ?? err);
  const detail = text ? ` (${name ? name + ': ' : ''}${text})` : '';
  if (name === 'NotFoundError' && during === 'request') return new TransportError('no-port', MESSAGES['no-port']);
  if (name === 'SecurityError' || name === 'NotAllowedError' || /permission|EACCES|access denied/i.test(text)) {
    return new TransportError('permission-denied', MESSAGES['permission-denied'] + detail);
  }
  if (during === 'open' && (name === 'NetworkError' || name === 'InvalidStateError' || /busy|in use|failed to open/i.test(text))) {
    return new TransportError('port-busy', MESSAGES['port-busy'] + detail);
  }
  if (during === 'read' || name === 'NetworkError' || name === 'BreakError' || name === 'FramingError') {
    return new TransportError('disconnected', MESSAGES.disconnected + detail);
  }
  return new TransportError('failed', MESSAGES.failed + detail);
}
