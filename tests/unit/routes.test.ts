import { describe, expect, it } from 'vitest';
import { checkRoutes, hashPath, resolveRoute, type Route } from '../../web/src/app/routes';

const page = async () => ({ mount() {} });
const routes: Route[] = [
  { path: '/interface', title: 'Interface', load: page },
  { path: '/spline-lab', title: 'Spline Lab', load: page },
];

describe('hashPath', () => {
  it.each([
    ['', '/'],
    ['#', '/'],
    ['#/', '/'],
    ['#/spline-lab', '/spline-lab'],
    ['#spline-lab', '/spline-lab'],
    ['#/spline-lab/', '/spline-lab'],
    ['#/spline-lab?points=3', '/spline-lab'],
  ])('%j → %j', (hash, path) => expect(hashPath(hash)).toBe(path));
});

describe('resolveRoute', () => {
  it('finds the route of a known hash', () => {
    const r = resolveRoute('#/spline-lab', routes, '/interface');
    expect(r.route.title).toBe('Spline Lab');
    expect(r.redirected).toBe(false);
  });
  it('falls back to the default route, flagged as a redirect, for empty and unknown hashes', () => {
    for (const hash of ['', '#/', '#/nope']) {
      const r = resolveRoute(hash, routes, '/interface');
      expect(r.route.path).toBe('/interface');
      expect(r.redirected).toBe(true);
    }
  });
  it('names the missing default route', () => {
    expect(() => resolveRoute('', routes, '/missing')).toThrow(/'\/missing' is not in the route table/);
  });
});

describe('checkRoutes', () => {
  it('accepts the table', () => expect(() => checkRoutes(routes)).not.toThrow());
  it('rejects duplicates and malformed paths, naming them', () => {
    expect(() => checkRoutes([...routes, { path: '/interface', title: 'x', load: page }])).toThrow(/'\/interface' appears twice/);
    expect(() => checkRoutes([{ path: 'spline', title: 'x', load: page }])).toThrow(/'spline' must look like/);
    expect(() => checkRoutes([{ path: '/Spline Lab', title: 'x', load: page }])).toThrow(/must look like/);
  });
});
