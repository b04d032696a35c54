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
  'no-frames':
    'Bytes arrive but no valid frame — is the Create at 57600 baud, or is this another device? Check that the ' +
    'port is the Create’s USB serial adapter; switching the robot off and on resets its baud rate to 57600.',
  disconnected: 'The robot was disconnected (cable pulled or robot switched off). The stop was attempted; ' +
    'reconnect the cable and click Connect.',
  failed: 'The connection failed.',
};

/** Errors the Web Serial reader reports without losing the port: the reader is re-acquired, the link stays. */
export const RECOVERABLE_READ_ERRORS = ['BufferOverrunError', 'FramingError', 'ParityError', 'BreakError'] as const;

const RECOVERABLE_TEXT: Record<(typeof RECOVERABLE_READ_ERRORS)[number], string> = {
  BufferOverrunError: 'a buffer overrun (bytes came faster than they were read; some were lost)',
  FramingError: 'a framing error (a byte with a bad stop bit: noise on the line or a wrong baud rate)',
  ParityError: 'a parity error (noise on the line)',
  BreakError: 'a break condition on the line',
};

/** The log line for a recoverable read error, or null if the error ends the link. */
export function recoverableReadError(err: unknown): string | null {
  const name = (err as { name?: string } | null)?.name ?? '';
  if (!(RECOVERABLE_READ_ERRORS as readonly string[]).includes(name)) return null;
  return `Serial ${RECOVERABLE_TEXT[name as (typeof RECOVERABLE_READ_ERRORS)[number]]}: reading goes on; a frame may have been lost.`;
}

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
  if (during === 'read' || name === 'NetworkError') {
    return new TransportError('disconnected', MESSAGES.disconnected + detail);
  }
  return new TransportError('failed', MESSAGES.failed + detail);
}
