#!/usr/bin/env python3
"""Import cycles between the files of each crate: a file's module uses another file's module
(through `crate::`, `super::` or `self::` paths); edges between a module and its own ancestors
are left out (a parent and its children). Prints each strongly connected component of more than one file; exits 1 if there is one.

Usage: python3 scripts/import_cycles.py"""
import re,os,sys,glob
ROOT=os.path.join(os.path.dirname(os.path.abspath(__file__)),'..')
roots=sorted(glob.glob(ROOT+'/app/src')+glob.glob(ROOT+'/crates/*/src')+glob.glob(ROOT+'/tasks/*/src'))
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
    # tarjan
    idx={};low={};st=[];on=set();res=[];c=[0]
    sys.setrecursionlimit(10000)
    def sc(v):
        idx[v]=low[v]=c[0];c[0]+=1;st.append(v);on.add(v)
        for w in edges[v]:
            if w not in idx: sc(w);low[v]=min(low[v],low[w])
            elif w in on: low[v]=min(low[v],idx[w])
        if low[v]==idx[v]:
            comp=[]
            while True:
                w=st.pop();on.discard(w);comp.append(w)
                if w==v: break
            if len(comp)>1: res.append(comp)
    for v in edges:
        if v not in idx: sc(v)
    for comp in res:
        total+=1
        print(os.path.relpath(root,ROOT),':',' <-> '.join('/'.join(x) or 'lib' for x in comp))
print('cycles:',total)
sys.exit(1 if total else 0)
