# Conventions of the WebXR generic hand's skin against its own surface (mm, in the paper frame of
# tools/testhands/webxr_hand.cpp: wrist joint at 0, z to the middle MCP, y dorsal), the figures
# in tools/testhands/README.md. Usage: /usr/bin/python3 conventions.py right.glb (needs numpy).
import json,struct,numpy as np,sys
fn=sys.argv[1]
b=open(fn,'rb').read(); l=struct.unpack('<I',b[12:16])[0]; j=json.loads(b[20:20+l]); binoff=20+l+8
def arr(i,dt,nc):
    acc=j['accessors'][i]; bv=j['bufferViews'][acc['bufferView']]
    o=binoff+bv.get('byteOffset',0)+acc.get('byteOffset',0)
    return np.frombuffer(b[o:o+acc['count']*nc*np.dtype(dt).itemsize],dtype=dt).reshape(-1,nc)
P=arr(0,'<f4',3).astype(float)*1000; I=arr(5,'<u2',1).reshape(-1,3)
# The joint nodes are siblings (translation = position in hand space), in WebXR order by name.
order=['wrist']+['thumb-'+p for p in ['metacarpal','phalanx-proximal','phalanx-distal','tip']]+[f+'-finger-'+p for f in ['index','middle','ring','pinky'] for p in ['metacarpal','phalanx-proximal','phalanx-intermediate','phalanx-distal','tip']]
byname={j['nodes'][ni]['name']:j['nodes'][ni] for ni in j['skins'][0]['joints']}
names=order
T=np.array([byname[n]['translation'] for n in order])*1000
left='left' in fn
z=T[11]-T[0]; z/=np.linalg.norm(z); x=T[6]-T[21]; x-=x@z*z; x/=np.linalg.norm(x)
if left: x=-x
y=np.cross(z,x); R=np.array([x,y,z])
P=(P-T[0])@R.T; T=(T-T[0])@R.T
def section(pt,n,near,rad):
    segs=[]
    d=(P-pt)@n
    for t in I:
        q=P[t]; dd=d[t]; e=[]
        for k in range(3):
            a,c=k,(k+1)%3
            if (dd[a]>0)!=(dd[c]>0): e.append(q[a]+dd[a]/(dd[a]-dd[c])*(q[c]-q[a]))
        if len(e)==2:
            m=(e[0]+e[1])/2
            if np.linalg.norm(m-near)<rad: segs.append((e[0],e[1]))
    L=np.array([np.linalg.norm(a-c) for a,c in segs]); M=np.array([(a+c)/2 for a,c in segs])
    return (L[:,None]*M).sum(0)/L.sum(), L.sum(), np.array([a for a,c in segs])
c,per,pts=section(np.zeros(3),np.array([0,0,1.]),np.zeros(3),60)
print(fn)
print('wrist joint vs the section through it (normal z): centroid %s, perimeter %.0f, y range %.1f..%.1f, x range %.1f..%.1f'%(np.round(c,1),per,pts[:,1].min(),pts[:,1].max(),pts[:,0].min(),pts[:,0].max()))
print('forearm end: z min %.1f'%P[:,2].min())
fing=[('thumb',1,4),('index',5,9),('middle',10,14),('ring',15,19),('little',20,24)]
for f,a,tip in fing:
    ls=[np.linalg.norm(T[k+1]-T[k]) for k in range(a,tip)]
    print('%-6s bones (metacarpal.. distal-to-tip joint) %s'%(f,' '.join('%.1f'%v for v in ls)))
    # tip joint: depth under the surface and the surface tip beyond it along DIP->tip
    d=T[tip]-T[tip-1]; d/=np.linalg.norm(d)
    near=P[np.linalg.norm(P-T[tip],axis=1)<20]
    st=near[np.argmax(near@d)]
    print('       tip joint %.1f mm under the surface, %.1f mm short of the surface tip along DIP->tip (surface tip %.1f from DIP)'%(np.linalg.norm(P-T[tip],axis=1).min(),(st-T[tip])@d,(st-T[tip-1])@d))
    # every joint against its section's centroid (plane normal to the bone into it)
    for k in range(a+ (1 if f!='thumb' else 0),tip):
        n=T[k+1]-T[k-1] if k>a else T[k+1]-T[k]; n/=np.linalg.norm(n)
        try:
            c,per,pts=section(T[k],n,T[k],14 if k>a+1 else 18)
            off=T[k]-c
            print('       %-34s off its section centroid: dorsal %+.1f x (radial on right.glb) %+.1f (3-D %.1f), section perimeter %.0f'%(names[k],off[1],off[0],np.linalg.norm(off),per))
        except Exception as e: print(names[k],'no section',e)
