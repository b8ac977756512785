// The legend's numbers: round linear ticks inside the range, decades on a log scale, short labels,
// and colours interpolated between the stops generated from the server's tables.
import { describe, expect, it } from 'vitest';
import { colormapAt, formatTick, linearTicks, logTicks } from '../src/view/colormap';
import { legendCategories } from '../src/view/Legend';

describe('legend', () => {
  it('linear ticks are 1, 2 or 5 times a power of ten apart and inside the range', () => {
    expect(linearTicks(0.04, 0.98, 5)).toEqual([0.2, 0.4, 0.6000000000000001, 0.8]);
    expect(linearTicks(-1, 1, 5)).toEqual([-1, -0.5, 0, 0.5, 1]);
    expect(linearTicks(3, 3, 5)).toEqual([3]);
  });

  it('log ticks are the decades inside the range, else linear ticks', () => {
    expect(logTicks(0.004, 35, 5)).toEqual([0.01, 0.1, 1, 10]);
    expect(logTicks(2, 9, 5)).toEqual(linearTicks(2, 9, 5));
    expect(logTicks(0, 10, 5)).toEqual(linearTicks(0, 10, 5));
  });

  it('labels have at most 4 significant digits', () => {
    expect([0.6000000000000001, 0, 12345.678, 1e-5, 2.5e6].map(formatTick)).toEqual(['0.6', '0', '12350', '1.0e-5', '2.5e6']);
  });

  it('colour maps end at the server tables\' first and last entries', () => {
    expect(colormapAt('viridis', 0)).toEqual([68, 1, 84]); // 0.267004, 0.004874, 0.329415
    expect(colormapAt('viridis', 1)).toEqual([253, 231, 37]); // 0.993248, 0.906157, 0.143936
    expect(colormapAt('grey', 0.5)).toEqual([128, 128, 128]);
    expect(colormapAt('no such map', 0)).toEqual(colormapAt('viridis', 0));
  });

  it('categorical legends show each label in the server\'s colour, the rest counted', () => {
    expect(legendCategories(['C', 'O', 'N'], [0x909090, 0xff0d0d, 0x3050f8])).toEqual({
      shown: [{ label: 'C', color: '#909090' }, { label: 'O', color: '#ff0d0d' }, { label: 'N', color: '#3050f8' }],
      more: 0,
    });
    const many = legendCategories(['a', 'b', 'c', 'd'], [1, 2], 2);
    expect(many).toEqual({ shown: [{ label: 'a', color: '#000001' }, { label: 'b', color: '#000002' }], more: 2 });
    expect(legendCategories(['x'], []).shown[0].color).toEqual('#808080');
  });
});
