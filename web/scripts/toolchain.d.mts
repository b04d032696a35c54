// Types of toolchain.mjs for the TypeScript tests that reuse it.
export const ROOT: string;
export const CORE: string;
export const TOOLS: string;
export const GENERATED: string;
export const WASM_TARGET: string;
export const WASM_OPT_ARGS: string[];
export function log(step: string, msg: string): void;
export function run(cmd: string, args: string[], opts?: object): void;
export function capture(cmd: string, args: string[], opts?: object): string | null;
export function lockedWasmBindgenVersion(): string;
export function userToolsRoot(version: string): string;
export function wasmBindgenBin(version?: string): string;
export function wasmBindgenVersion(bin: string): string | null;
export function optimiseWasm(input: string, output: string): void;
export function chromePath(): string | null;
