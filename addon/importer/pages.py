"""Which objects share one lightmap image (a page).  bpy-free.

A material has one image node, so every object it is on must find its own light in the same
image through its own "RadBake" UVs: imported scenes (OBJ/MTL, glTF) share one material among
many objects, and a per-object image showed one object's bake on all of them (issue 13).  So
objects linked through shared materials (transitively) are packed into one page; an object
alone keeps its own image, as before.

Objects sharing a mesh share its UV layer, hence its place on a page: only one of them can be
on a page (the others would read the same texels), so each further one keeps its own image
and the shared-material warning stays for it.
"""


def group(objects):
    """objects: [(object name, mesh name, material names)] in bake order.  Returns pages as
    lists of indices into objects, each in bake order, pages ordered by their first object."""
    parent = list(range(len(objects)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    first_of_mesh, by_material = {}, {}
    alone = set()
    for i, (_, mesh, _mats) in enumerate(objects):
        if mesh in first_of_mesh:
            alone.add(i)             # a linked duplicate: its UVs are the first user's
        else:
            first_of_mesh[mesh] = i
    for i, (_, _mesh, mats) in enumerate(objects):
        if i in alone:
            continue
        for m in mats:
            j = by_material.setdefault(m, i)
            a, b = find(i), find(j)
            if a != b:
                parent[max(a, b)] = min(a, b)
    pages = {}
    for i in range(len(objects)):
        pages.setdefault(i if i in alone else find(i), []).append(i)
    return [pages[k] for k in sorted(pages)]


def fill(areas, capacity):
    """Groups of `areas` texels (from group(), each at most `capacity`: one page must hold a
    group, since its objects share a material's one image node) onto as few pages of
    `capacity` texels as first-fit decreasing finds (within 11/9 of the fewest).  Returns
    pages as lists of group indices, each in group order, pages ordered by their first group."""
    order = sorted(range(len(areas)), key=lambda g: (-areas[g], g))
    free, pages = [], []
    for g in order:
        for k, room in enumerate(free):
            if areas[g] <= room:
                free[k] -= areas[g]
                pages[k].append(g)
                break
        else:
            free.append(capacity - areas[g])
            pages.append([g])
    return sorted((sorted(p) for p in pages), key=lambda p: p[0])
