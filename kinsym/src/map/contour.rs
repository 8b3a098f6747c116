//! Contours of functions sampled on a grid: marching squares, and isolated zeros of functions that keep their sign.

/// Zero-crossing segments of a function sampled on the nodes of an n×n cell grid.
pub(super) fn marching_squares(
    n: usize,
    v: &dyn Fn(usize, usize) -> f64,
    coord: &dyn Fn(usize) -> f64,
) -> Vec<((f64, f64), (f64, f64))> {
    let mut out = Vec::new();
    for r in 0..n {
        for c in 0..n {
            let corners = [(r, c), (r, c + 1), (r + 1, c + 1), (r + 1, c)];
            let vals: Vec<f64> = corners.iter().map(|&(a, b)| v(a, b)).collect();
            if vals.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let mut pts = Vec::new();
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                let (va, vb) = (vals[a], vals[b]);
                if (va > 0.0) != (vb > 0.0) {
                    let t = va / (va - vb);
                    let (ra, ca) = corners[a];
                    let (rb, cb) = corners[b];
                    let x = coord(ca) + t * (coord(cb) - coord(ca));
                    let y = coord(ra) + t * (coord(rb) - coord(ra));
                    pts.push((x, y));
                }
            }
            if pts.len() == 2 {
                out.push((pts[0], pts[1]));
            } else if pts.len() == 4 {
                // Saddle: pair the crossings by the sign at the centre.
                let centre = vals.iter().sum::<f64>() / 4.0;
                if (centre > 0.0) == (vals[0] > 0.0) {
                    out.push((pts[0], pts[3]));
                    out.push((pts[1], pts[2]));
                } else {
                    out.push((pts[0], pts[1]));
                    out.push((pts[2], pts[3]));
                }
            }
        }
    }
    out
}

/// Grid nodes where a function that keeps its sign has a strict local minimum of |v| far
/// below its typical size: the isolated real zeros of a sum of squares, to grid accuracy.
pub(super) fn isolated_zeros(
    n: usize,
    v: &dyn Fn(usize, usize) -> f64,
    coord: &dyn Fn(usize) -> f64,
) -> Vec<(f64, f64)> {
    let max = (0..=n)
        .flat_map(|r| (0..=n).map(move |c| (r, c)))
        .map(|(r, c)| v(r, c).abs())
        .fold(0.0, f64::max);
    let mut out = Vec::new();
    for r in 0..=n {
        for c in 0..=n {
            let x = v(r, c).abs();
            if x.is_nan() || x >= 1e-2 * max {
                continue;
            }
            let mut minimal = true;
            for (dr, dc) in
                [(-1i64, -1i64), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]
            {
                let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                if rr < 0 || cc < 0 || rr > n as i64 || cc > n as i64 {
                    continue;
                }
                if v(rr as usize, cc as usize).abs() < x {
                    minimal = false;
                }
            }
            if minimal {
                out.push((coord(c), coord(r)));
            }
        }
    }
    out
}
