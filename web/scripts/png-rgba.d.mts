// Types of png-rgba.mjs for the TypeScript tests that reuse it.
export function decodePngRgba(bytes: Uint8Array, name?: string): { width: number; height: number; rgba: Uint8Array };
