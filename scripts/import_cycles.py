#!/usr/bin/env python3
"""Import cycles in each crate, between its files and between its folders: a file's module uses
another file's module (through `crate::`, `super::` or `self::` paths); edges between a module
and its own ancestors are left out (a parent and its children). At the folder level every module
stands for everything below it, and the modules side by side in one folder must not use each
other in a circle either (e.g. `stages` using `report` while `report` uses a record defined under
`stages`). Prints each strongly connected component of more than one module; exits 1 if there is
one.

Usage: python3 scripts/import_cycles.py"""
import re,os,sys,glob
ROOT=os.path.join(os.path.dirname(os.path.abspath(__file__)),'..')
roots=sorted(glob.glob(ROOT+'/app/src')+glob.glob(ROOT+'/crates/*/src')+glob.glob(ROOT+'/tasks/*/src'))
def components(edges):
    """The strongly connected components of more than one node (Tarjan)."""
    idx={};low={};st=[];on=set();res=[];c=[0]
    def sc(v):
        idx[v]=low[v]=c[0];c[0]+=1;st.append(v);on.add(v)
        for w in edges.get(v,()):
            if w not in idx: sc(w);low[v]=min(low[v],low[w])
            elif w in on: low[v]=min(low[v],idx[w])
        if low[v]==idx[v]:
            comp=[]
            while True:
                w=st.pop();on.discard(w);comp.append(w)
                if w==v: break
            if len(comp)>1: res.append(comp)
    for v in list(edges):
        if v not in idx: sc(v)
    return res
def comp_is_files(comp,mod,d):
    """A component of leaf files is the file-level check's already."""
    return all(not any(m[:d]==x and len(m)>d for m in mod) for x in comp)
sys.setrecursionlimit(10000)
total=0
for root in roots:
    files=[f for f in glob.glob(root+'/**/*.rs',recursive=True)]
    mod={}
    for f in files:
        rel=os.path.relpath(f,root)[:-3].split('/')
        if rel[-1] in ('lib','main'): rel=rel[:-1]
        if rel and rel[-1]=='mod': rel=rel[:-1]
        mod[tuple(rel)]=f
    def resolve(path):
        # longest known module prefix of path
        for k in range(len(path),-1,-1):
            if tuple(path[:k]) in mod: return tuple(path[:k])
        return ()
    edges={m:set() for m in mod}
    for m,f in mod.items():
        s=open(f).read()
        s=re.sub(r'//[^\n]*','',s)
        # expand use groups roughly: collect all paths crate::a::b or super::a
        for mt in re.finditer(r'\b(crate|super|self)((?:::\w+)+)(::\{([^;]*?)\})?',s):
            head=mt.group(1); parts=[p for p in mt.group(2).split('::') if p]
            if head=='crate': base=[]
            elif head=='self': base=list(m) if not f.endswith(('mod.rs','lib.rs')) and not os.path.isdir(f[:-3]) else list(m)
            else:
                base=list(m)[:-1]
                while parts and parts[0]=='super': base=base[:-1]; parts=parts[1:]
            groups=[[]]
            if mt.group(4):
                groups=[[q.strip() for q in g.strip().split('::') if q.strip()] for g in mt.group(4).split(',')]
            for g in groups:
                t=resolve(base+parts+g)
                if t!=m and not (m[:len(t)]==t) and not (t[:len(m)]==m):
                    edges[m].add(t)
    for comp in components(edges):
        total+=1
        print(os.path.relpath(root,ROOT),':',' <-> '.join('/'.join(x) or 'lib' for x in comp))
    # Folders: each module's edges lifted to the children of the folder both ends sit in.
    depth=max(len(m) for m in mod)
    for d in range(1,depth+1):
        lifted={}
        for m,ts in edges.items():
            for t in ts:
                if len(m)>=d and len(t)>=d and m[:d-1]==t[:d-1] and m[:d]!=t[:d]:
                    lifted.setdefault(m[:d],set()).add(t[:d])
                    lifted.setdefault(t[:d],set())
        for comp in components(lifted):
            if comp_is_files(comp,mod,d): continue
            total+=1
            print(os.path.relpath(root,ROOT),': folders',' <-> '.join('/'.join(x) for x in comp))
print('cycles:',total)
sys.exit(1 if total else 0)
