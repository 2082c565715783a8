//! Unit tests of the transparency stage: Snell, blending, tint, list order
//! and bounds, the composite.

use std::cmp::Ordering;

use glam::DVec3;

use super::lists::*;
use super::optics::*;
use super::*;

fn deg(a: f64) -> f64 {
    a.to_radians()
}

/// V at `theta` degrees from the normal +Y, in the XY plane.
fn view_at(theta: f64) -> DVec3 {
    DVec3::new(-libm::sin(deg(theta)), libm::cos(deg(theta)), 0.0)
}

#[test]
fn snell_angles() {
    for (theta, eta) in [
        (0.0, 1.0 / 1.5),
        (30.0, 1.0 / 1.5),
        (60.0, 1.0 / 1.33),
        (89.9, 0.5),
        (20.0, 1.5),
        (41.0, 1.5),
    ] {
        let Refraction::Transmitted { dir, cos_t } = refract(DVec3::Y, view_at(theta), eta) else {
            panic!("{theta}° at η {eta}: unexpected TIR");
        };
        let sin_t = eta * libm::sin(deg(theta));
        assert!((dir.length() - 1.0).abs() < 1e-12);
        assert!((dir.x - sin_t).abs() < 1e-12, "{theta}: {dir}");
        assert!(dir.y < 0.0 && (-dir.y - cos_t).abs() < 1e-12);
        assert!((cos_t - (1.0 - sin_t * sin_t).sqrt()).abs() < 1e-12);
    }
}

#[test]
fn total_internal_reflection_beyond_the_critical_angle() {
    // Glass to air: critical angle asin(1/1.5) = 41.81°.
    let critical = libm::asin(1.0 / 1.5).to_degrees();
    assert!(matches!(
        refract(DVec3::Y, view_at(critical - 0.01), 1.5),
        Refraction::Transmitted { .. }
    ));
    assert_eq!(
        refract(DVec3::Y, view_at(critical + 0.01), 1.5),
        Refraction::Total
    );
    assert_eq!(refract(DVec3::Y, view_at(80.0), 1.5), Refraction::Total);
    // Entering a denser medium never reflects totally.
    assert!(matches!(
        refract(DVec3::Y, view_at(89.999), 1.0 / 1.5),
        Refraction::Transmitted { .. }
    ));
}

#[test]
fn equal_indices_keep_the_view_ray() {
    for theta in [0.0, 10.0, 75.0, 90.0] {
        let v = view_at(theta);
        assert_eq!(
            refract(DVec3::Y, v, 1.0),
            Refraction::Transmitted {
                dir: -v,
                cos_t: DVec3::Y.dot(v).clamp(0.0, 1.0)
            }
        );
    }
}

#[test]
fn no_nan_at_the_edges() {
    let grazing = [
        view_at(90.0),
        DVec3::X,
        view_at(89.9999999),
        DVec3::new(1.0, 1e-300, 0.0).normalize(),
    ];
    let etas = [
        1e-300,
        1e-12,
        0.5,
        1.0 - 1e-16,
        1.0,
        1.0 + 1e-16,
        1.5,
        1e12,
        1e300,
        f64::MAX,
        f64::INFINITY,
        0.0,
        f64::NAN,
    ];
    for v in grazing
        .iter()
        .copied()
        .chain([DVec3::Y, view_at(30.0), -DVec3::Y])
    {
        for eta in etas {
            match refract(DVec3::Y, v, eta) {
                Refraction::Total => {}
                Refraction::Transmitted { dir, cos_t } => {
                    assert!(
                        dir.is_finite() && cos_t.is_finite(),
                        "v {v} η {eta}: {dir} {cos_t}"
                    );
                    assert!((dir.length() - 1.0).abs() < 1e-9, "v {v} η {eta}: {dir}");
                    assert!((0.0..=1.0).contains(&cos_t));
                }
            }
        }
    }
    // η_r → 0 (η huge): only normal incidence passes, along −N.
    assert_eq!(
        refract(DVec3::Y, DVec3::Y, 1e300),
        Refraction::Transmitted {
            dir: -DVec3::Y,
            cos_t: 1.0
        }
    );
    assert_eq!(refract(DVec3::Y, view_at(1.0), 1e300), Refraction::Total);
}

#[test]
fn blend_identities_hold_bit_for_bit() {
    let mut s = 0x2545_f491_4f6c_dd1du64;
    for _ in 0..10_000 {
        let mut c = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32
        };
        let r = [c(), c(), c()];
        let t = [c(), c(), c()];
        assert_eq!(blend(r, 0.0, t).map(f32::to_bits), r.map(f32::to_bits));
        assert_eq!(blend(r, 1.0, t).map(f32::to_bits), t.map(f32::to_bits));
    }
    assert_eq!(blend([1.0; 3], 0.25, [0.0; 3]), [0.75; 3]);
}

#[test]
fn ranks_follow_values_not_order() {
    let o = |kt: f64| Optics {
        kt,
        ior: 1.5,
        thickness: None,
        tint: DVec3::ONE,
        rank: 0,
    };
    let a = Optics::ranked(vec![o(0.5), o(0.2), o(0.5), o(0.9)]);
    let b = Optics::ranked(vec![o(0.9), o(0.5), o(0.2), o(0.5)]);
    assert_eq!(a.iter().map(|o| o.rank).collect::<Vec<_>>(), [1, 0, 1, 2]);
    assert_eq!(b.iter().map(|o| o.rank).collect::<Vec<_>>(), [2, 1, 0, 1]);
}

fn frag(pixel: usize, q: f32, object: usize, c: f32) -> Fragment {
    Fragment::new(pixel, q, object, false, 0, [c; 3], [0.0, 0.0, 1.0])
}

#[test]
fn band_lists_sort_and_keep_the_nearest() {
    let mut band = BandLists::new(4, 0);
    // Pixel 2 gets MAX_FRAGMENTS + 5 fragments in a scrambled order.
    for k in 0..MAX_FRAGMENTS + 5 {
        let q = ((k * 5) % (MAX_FRAGMENTS + 5)) as f32 + 1.0;
        band.push(frag(2, q, k, 0.5), &[]);
    }
    band.push(frag(0, 0.5, 99, 0.1), &[]);
    let lists = FragmentLists::finish(&mut [band], (2, 2), 1, FragmentLists::empty());
    assert_eq!(lists.len(), MAX_FRAGMENTS + 1);
    let (first, run) = lists.at(2);
    assert_eq!((first, run.len()), (1, MAX_FRAGMENTS));
    // Nearest (largest q) first; the farthest five were dropped.
    let qs: Vec<f32> = run.iter().map(|f| f.q).collect();
    let want: Vec<f32> = (0..MAX_FRAGMENTS)
        .map(|k| (MAX_FRAGMENTS + 5 - k) as f32)
        .collect();
    assert_eq!(qs, want);
    assert_eq!(lists.at(1).1.len(), 0);
    assert_eq!(lists.at(0).1[0].object(), 99);
}

#[test]
fn compaction_bounds_memory_and_keeps_the_same_fragments() {
    // One pixel, many more fragments than the band's limit (2·16·1):
    // the band compacts while filling; the result is the nearest 16
    // whatever the order of arrival.
    let make = |order: &mut dyn Iterator<Item = usize>| {
        let mut band = BandLists::new(1, 1);
        let mut most = 0;
        for k in order {
            band.push(frag(0, k as f32, k, k as f32), &[[k as f32; 3]]);
            most = most.max(band.frags.capacity());
        }
        assert!(most <= 2 * MAX_FRAGMENTS, "capacity {most}");
        FragmentLists::finish(&mut [band], (1, 1), 1, FragmentLists::empty())
    };
    let a = make(&mut (0..1000));
    let b = make(&mut (0..1000).rev());
    let c = make(&mut (0..1000).map(|k| (k * 389) % 1000));
    assert_eq!(a.fragments(), b.fragments());
    assert_eq!(a.fragments(), c.fragments());
    assert_eq!(a.len(), MAX_FRAGMENTS);
    assert_eq!(a.fragments()[0].q, 999.0);
    for i in 0..a.len() {
        assert_eq!(
            a.extra(i),
            &[[a.fragments()[i].q; 3]],
            "payload follows its fragment"
        );
    }
}

#[test]
fn ties_are_broken_by_content() {
    // Equal depth: the order is by colour whatever the object index.
    let (x, y) = (frag(0, 1.0, 5, 0.2), frag(0, 1.0, 1, 0.7));
    assert_eq!(x.order(&y), Ordering::Less);
    assert_eq!(y.order(&x), Ordering::Greater);
    // Only identical content falls back to the object index.
    let (x, y) = (frag(0, 1.0, 5, 0.2), frag(0, 1.0, 1, 0.2));
    assert_eq!(x.order(&y), Ordering::Greater);
    assert_eq!(x.order(&x), Ordering::Equal);
}

#[test]
fn every_pixels_list_is_found_in_constant_time() {
    // A 37 × 9 image in bands of 3 rows, fragments scattered over a few
    // rows (some rows empty, some spans one pixel wide): `at` returns
    // exactly the fragments of each pixel, in order, and the index of
    // the first, as a search of the whole list would.
    let (w, h) = (37usize, 9usize);
    let mut state = 12345u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) as usize
    };
    let mut bands: Vec<BandLists<Fragment>> = (0..3).map(|_| BandLists::new(3 * w, 0)).collect();
    for k in 0..120 {
        let y = [0, 2, 2, 4, 5, 5, 5, 8][next() % 8];
        let x = if y == 4 { 17 } else { next() % w };
        let p = y * w + x;
        bands[y / 3].push(frag(p, (next() % 50) as f32 + 1.0, k, 0.5), &[]);
    }
    let lists = FragmentLists::finish(&mut bands, (w, h), 2, FragmentLists::empty());
    let all = lists.fragments();
    for p in 0..w * h {
        let first = all.partition_point(|f| (f.pixel as usize) < p);
        let n = all[first..].partition_point(|f| f.pixel as usize == p);
        let (at, run) = lists.at(p);
        assert_eq!(run, &all[first..first + n], "pixel {p}");
        if n > 0 {
            assert_eq!(at, first, "pixel {p}");
        }
    }
    assert_eq!(lists.at(w * h).1.len(), 0);
    assert_eq!(lists.at(usize::MAX / 2).1.len(), 0);
}

/// A fixed-seed xorshift generator: `next(m)` is in `0..m`.
fn xorshift(mut seed: u64) -> impl FnMut(u64) -> u64 {
    move |m: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % m
    }
}

#[test]
fn the_counting_sort_orders_as_a_comparison_sort() {
    // Dense (the counting path) and sparse (the comparison path) bands,
    // with ties in q and duplicate fragments.
    let mut next = xorshift(0x2545_f491_u64);
    for (n, pixels) in [(0, 1), (1, 1), (500, 64), (3000, 700), (200, 1_000_000)] {
        let frags: Vec<ShadowFragment> = (0..n)
            .map(|_| ShadowFragment {
                texel: 5000 + next(pixels) as u32,
                q: next(4) as f32 * 0.25,
                rank: next(2) as u32,
                object: next(3) as u32,
            })
            .collect();
        let idx = sorted_order(&frags);
        let mut want: Vec<u32> = (0..n as u32).collect();
        want.sort_by(|&a, &b| {
            let (fa, fb) = (&frags[a as usize], &frags[b as usize]);
            fa.pixel()
                .cmp(&fb.pixel())
                .then_with(|| fa.order(fb))
                .then(a.cmp(&b))
        });
        assert_eq!(idx, want, "{n} fragments over {pixels} texels");
    }
}

#[test]
fn kept_bands_give_the_lists_fresh_ones_do() {
    // A pass over a large image leaves its bands with room far beyond a
    // small pass's limit; the small pass must compact at its own limit
    // and finish to exactly the lists of fresh bands, on every reuse.
    let mut next = xorshift(0x9e37_79b9_u64);
    let small: Vec<(usize, Fragment)> = (0..5000)
        .map(|k| {
            let p = next(4) as usize;
            (p / 2, frag(p, (next(100) + 1) as f32, k % 7, 0.5))
        })
        .collect();
    let large: Vec<(usize, Fragment)> = (0..20_000)
        .map(|k| {
            let p = next(4096) as usize;
            (p / 2048, frag(p, (next(100) + 1) as f32, k % 7, 0.5))
        })
        .collect();
    let fill = |buffers: &mut ListBuffers<Fragment>, frags: &[(usize, Fragment)], w: usize| {
        let bands = buffers.bands(2, w, 0);
        for &(b, f) in frags {
            bands[b].push(f, &[]);
            // Compacted at the band's own limit, whatever its room.
            assert!(bands[b].len() <= 2 * MAX_FRAGMENTS * w);
        }
        buffers.finish((w, 2), 1)
    };
    let fresh = fill(&mut ListBuffers::default(), &small, 2);
    assert_eq!(
        fresh.len(),
        4 * MAX_FRAGMENTS,
        "each pixel keeps its nearest"
    );
    let fresh_large = fill(&mut ListBuffers::default(), &large, 2048);
    let mut kept = ListBuffers::default();
    for _ in 0..2 {
        let big = fill(&mut kept, &large, 2048);
        assert_eq!(big.fragments(), fresh_large.fragments());
        kept.recycle(big);
        let room = kept.bands(2, 2, 0)[0].frags.capacity();
        assert!(
            room > 2 * MAX_FRAGMENTS * 2,
            "the kept band has room {room}"
        );
        let again = fill(&mut kept, &small, 2);
        assert_eq!(again.fragments(), fresh.fragments());
        kept.recycle(again);
    }
}

#[test]
fn finished_lists_are_each_pixels_nearest_with_their_payload() {
    // Three bands of two rows of 3 pixels, payload of two values, finished
    // into fresh storage, into a larger list's and into a smaller one's:
    // always the nearest MAX_FRAGMENTS of each pixel, sorted, each with
    // its own payload, as a comparison sort of all of them gives.
    let mut next = xorshift(0x2545_f491_u64);
    let (w, rows_per_band, nbands) = (3usize, 2usize, 3usize);
    let make = |n: usize, next: &mut dyn FnMut(u64) -> u64| -> Vec<Fragment> {
        (0..n)
            .map(|k| {
                let p = next((w * rows_per_band * nbands) as u64) as usize;
                frag(p, (next(50) + 1) as f32, k % 5, (next(4) as f32) * 0.25)
            })
            .collect()
    };
    let payload = |f: &Fragment| [[f.q, f.pixel as f32, 1.0], [f.color[0], 2.0, 3.0]];
    let want = |all: &[Fragment]| -> Vec<Fragment> {
        let mut sorted = all.to_vec();
        sorted.sort_by(|a, b| a.pixel.cmp(&b.pixel).then_with(|| a.order(b)));
        let mut kept: Vec<Fragment> = Vec::new();
        for f in sorted {
            let same = kept.iter().rev().take_while(|g| g.pixel == f.pixel).count();
            if same < MAX_FRAGMENTS {
                kept.push(f);
            }
        }
        kept
    };
    let fill = |buffers: &mut ListBuffers<Fragment>, all: &[Fragment]| {
        let bands = buffers.bands(nbands, w * rows_per_band, 2);
        for f in all {
            let b = f.pixel as usize / (w * rows_per_band);
            bands[b].push(*f, &payload(f));
        }
        buffers.finish((w, rows_per_band * nbands), 2)
    };
    let mut buffers = ListBuffers::default();
    for n in [400, 2000, 30, 0, 700] {
        let all = make(n, &mut next);
        let lists = fill(&mut buffers, &all);
        let expect = want(&all);
        assert_eq!(lists.fragments(), &expect[..], "{n} fragments");
        for (i, f) in lists.fragments().iter().enumerate() {
            assert_eq!(lists.extra(i), &payload(f)[..], "payload of fragment {i}");
        }
        for p in 0..w * rows_per_band * nbands {
            let (first, run) = lists.at(p);
            assert!(run.iter().all(|f| f.pixel as usize == p));
            assert_eq!(
                run.len(),
                expect.iter().filter(|f| f.pixel as usize == p).count()
            );
            assert!(run.is_empty() || lists.fragments()[first] == run[0]);
        }
        buffers.recycle(lists);
    }
}
